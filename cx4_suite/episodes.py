"""One episode of a cx4 environment, step by step: the loop evaluation, sweeps, plots,
rendering and the benchmarks share.

    for time_step in episodes.steps(env):            # a scripted task
      ...
    for time_step in episodes.steps(env, 'expert'):   # an agent task, its packaged expert
      ...

A policy is `policy(time_step) -> action`; None steps a scripted task (its
action spec is empty) with an empty action; 'expert' is the task's packaged
expert (`expert_policy`).
"""

import numpy as np

from cx4_suite import errors

EXPERT = 'expert'  # the policy name of a task's packaged expert


def steps(env, policy=None):
  """Yields the time steps of one episode of `env`: the reset's, then one per step to the last.

  The policy is checked against the environment at once, before the reset.

  Raises:
    InvalidParameterError: for a policy missing on an agent task, or given to a
      scripted task.
  """
  return _steps(env, actor(env, policy))


def _steps(env, act):
  time_step = env.reset()
  yield time_step
  while not time_step.last():
    time_step = env.step(act(time_step))
    yield time_step


def expert_policy(env):
  """Returns the packaged expert of `env`'s task, `policy(time_step) -> action`.

  The expert is the task's scripted state machine acting through the task's
  action mode; it is bound to `env` and follows its episodes across resets.

  Raises:
    UnknownNameError: for a task without an expert.
  """
  return env.task.expert_policy(env.physics)


def actor(env, policy):
  """Returns `act(time_step) -> action` for the environment, checking `policy` fits it."""
  _check_fits(env, policy)
  if isinstance(policy, str):  # 'expert', the one name `_check_fits` lets through
    return expert_policy(env)
  return policy if policy is not None else zeros_policy(env.action_spec())


def needs_policy(env):
  """Returns whether the environment takes actions (a non-empty action spec)."""
  return int(np.prod(env.action_spec().shape)) > 0


def check_policy(env, policy, task_name=None):
  """Checks that `policy` is given exactly when the environment takes actions, and that
  a task asked for its expert has one.

  Raises:
    InvalidParameterError: for a missing policy on an agent task, a policy given
      to a scripted task, or a name other than 'expert'.
    UnknownNameError: for 'expert' on a task without one.
  """
  _check_fits(env, policy, task_name)
  if isinstance(policy, str):
    expert_policy(env)


def _check_fits(env, policy, task_name=None):
  """The checks of `check_policy` that need no expert built."""
  if (isinstance(policy, str) and policy != EXPERT) or not (
      policy is None or isinstance(policy, str) or callable(policy)):
    raise errors.InvalidParameterError(
        f'policy must be a callable policy(time_step) -> action, {EXPERT!r} or None,'
        f' got {policy!r}', parameter='policy', value=policy)
  task = 'this task' if task_name is None else f'task {task_name!r}'
  if needs_policy(env) and policy is None:
    raise errors.InvalidParameterError(
        f'{task} takes an action of shape {env.action_spec().shape} every step:'
        f' pass policy(time_step) -> action or {EXPERT!r}, got policy=None')
  if not needs_policy(env) and policy is not None:
    raise errors.InvalidParameterError(
        f'{task} is scripted (its action spec is empty): it takes no policy, got {policy!r}')


def zeros_policy(action_spec):
  """Returns a policy that always acts with zeros of `action_spec` (what a scripted task takes)."""
  action = np.zeros(action_spec.shape, dtype=action_spec.dtype)
  return lambda time_step: action
