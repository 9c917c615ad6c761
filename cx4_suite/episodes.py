"""One episode of a cx4 environment, step by step: the loop evaluation, sweeps, plots,
rendering and the benchmarks share.

    for time_step in episodes.steps(env):            # a scripted task
      ...
    for time_step in episodes.steps(env, 'expert'):   # an agent task, its packaged expert
      ...

A policy is `policy(time_step) -> action`; None steps a scripted task (its
action spec is empty) with an empty action; 'expert' is the task's packaged
expert (`expert_policy`); `from_spec` imports one named 'module:name'. A
policy of one's own that raises (an error not of cx4_suite's, or SystemExit)
stops the episode with `errors.PolicyError` naming it, the original chained,
and one that cannot take a time step at all (`os:system`) is named as no policy.
"""

import importlib

import numpy as np
from dm_control.rl import control

from cx4_suite import _dm_control
from cx4_suite import errors
from cx4_suite import validation

EXPERT = 'expert'  # the policy name of a task's packaged expert
EXCERPT = 80  # characters of a failing policy's error quoted in the message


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


def check_environment(env, parameter='env'):
  """Raises unless `env` is a cx4 environment (a `control.Environment` of a cx4 task, as
  `suite.load` returns) whose physics has not been freed.

  Raises:
    InvalidParameterError: for anything else.
    EnvironmentClosedError: for an environment whose physics was freed.
  """
  if not isinstance(env, control.Environment) or not hasattr(env.task, 'episode_metrics'):
    raise validation.invalid(parameter, "must be a cx4 environment (suite.load('cx4', ...))",
                             env)
  _dm_control.check_not_freed(env.physics)


def expert_policy(env):
  """Returns the packaged expert of `env`'s task, `policy(time_step) -> action`.

  The expert is a controller of its own (`tasks.experts`), not the scripted
  tasks' state machine: it decides from the task's observation alone and acts
  through the task's action mode; it is bound to `env` and follows its episodes
  across resets.

  Raises:
    InvalidParameterError: for an `env` that is not a cx4 environment.
    UnknownNameError: for a task without an expert.
  """
  check_environment(env)
  return env.task.expert_policy(env.physics)


def actor(env, policy):
  """Returns `act(time_step) -> action` for the environment, checking `policy` fits it."""
  _check_fits(env, policy)
  if isinstance(policy, str):  # 'expert', the one name `_check_fits` lets through
    return expert_policy(env)
  return reported(policy) if policy is not None else zeros_policy(env.action_spec())


def reported(policy):
  """Returns `policy` wrapped so that what it raises says so: an error of cx4_suite's (an
  episode's failure) as it is; anything else, SystemExit included, as `errors.PolicyError`
  naming the policy and the call, the original chained, and a `TypeError` of the call
  itself (no line of the policy ran: it takes no time step) as no policy at all."""
  calls = 0

  def act(time_step):
    nonlocal calls
    calls += 1
    try:
      return policy(time_step)
    except errors.Cx4Error:
      raise
    except (Exception, SystemExit) as failure:  # a policy of one's own may raise anything
      raise _policy_failure(policy, calls, failure) from failure

  return act


def _policy_failure(policy, calls, failure):
  """Returns the error that stands for `failure`, raised by the `calls`-th call of `policy`."""
  text = ' '.join(str(failure).split())
  text = text if len(text) <= EXCERPT else text[:EXCERPT] + '...'
  raised = f'{type(failure).__name__}: {text}' if text else type(failure).__name__
  name = policy_name(policy)
  if isinstance(failure, TypeError) and failure.__traceback__.tb_next is None:
    return errors.PolicyError(
        f'policy {name} is not a policy(time_step) -> action: called with a time step, it'
        f' raised {raised}')
  when = 'at its first call' if calls == 1 else f'at its call {calls}'
  return errors.PolicyError(f'policy {name} raised {raised} ({when})')


def policy_name(policy):
  """Returns the name a record stores of a `policy`: None, 'expert', or the 'module:name'
  of a function (as --policy takes it), or of the class of a callable object (whose
  settings the name does not tell)."""
  if policy is None or isinstance(policy, str):
    return policy
  named = policy if hasattr(policy, '__qualname__') else type(policy)
  return f'{named.__module__}:{named.__qualname__}'


def from_spec(spec, parameter='policy'):
  """Returns the policy `spec` names: the callable NAME of module MODULE for 'MODULE:NAME',
  'expert' (the task's packaged expert) as it is, or None for None.

  Raises:
    InvalidParameterError: for a spec of another form, a module that cannot be
      imported, a name it lacks, or something that is not callable.
    PolicyError: for a module whose import raised an error of its own (chained).
  """
  if spec is None or spec == EXPERT:
    return spec
  if not isinstance(spec, str):
    raise validation.invalid(parameter, f'must be MODULE:NAME or {EXPERT!r}', spec)
  module_name, colon, name = spec.partition(':')
  if not colon or not module_name or not name:
    raise validation.invalid(parameter, f'must be MODULE:NAME or {EXPERT!r}', spec)
  try:
    module = importlib.import_module(module_name)
  except ImportError as missing:
    raise errors.InvalidParameterError(
        f'{parameter} {spec}: cannot import {module_name!r} ({missing})', parameter=parameter,
        value=spec) from None
  except (Exception, SystemExit) as failure:  # pylint: disable=broad-except  # a module may raise anything
    raise errors.PolicyError(
        f'{parameter} {spec}: importing {module_name!r} raised {type(failure).__name__}:'
        f' {failure}') from failure
  policy = getattr(module, name, None)
  if policy is None:
    raise errors.InvalidParameterError(
        f'{parameter} {spec}: module {module_name!r} has no {name!r}', parameter=parameter,
        value=spec)
  if not callable(policy):
    raise errors.InvalidParameterError(f'{parameter} {spec}: {policy!r} is not callable',
                                       parameter=parameter, value=spec)
  return policy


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
