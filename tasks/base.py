"""The base of the cx4 tasks: dm_control.suite's `base.Task` contract, and the interface
that evaluation, sweeps, rendering and plots rely on.

Importing `dm_control.suite` imports every domain of dm_control's own suite (206
modules, scipy among them), in every process, sweep workers included: measured in a
process that had imported cx4_suite (dm_control 1.0.53, two shared cores), 0.25-0.31 s
of CPU time and 18-20 MB more resident memory (VmRSS). This class keeps the same
contract without that import: `random`, `visualize_reward` (the self/effector/target
materials blend towards their _highlight variants as the reward rises, reward ** 4, as
in dm_control), the action spec of the physics' actuators, and `before_step` writing the
action to the controls, all through dm_control's public API
(`tests/test_dm_control_adapter.py` checks it against `dm_control.suite.base.Task` of
the installed release). On top of it every cx4 task has `set_up`, `state`,
`commanded_position`, `success`, `failure_reason`, `episode_metrics` and
`expert_policy`, with the defaults below. `AgentTask` is the base of the tasks an agent
acts in, in one of `actions.MODES`.
"""

import math
import numbers

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control

from cx4_suite import errors
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import common

_MATERIALS = ('self', 'effector', 'target')
SEED_LIMIT = 2 ** 32  # numpy.random.RandomState takes seeds below this


def random_state(random):
  """Returns a `numpy.random.RandomState` from `random`: None, an integer seed (Python or
  numpy) in [0, 2**32), or a RandomState."""
  if isinstance(random, np.random.RandomState):
    return random
  if random is not None and (isinstance(random, (bool, np.bool_))
                             or not isinstance(random, numbers.Integral)
                             or not 0 <= random < SEED_LIMIT):
    raise errors.InvalidParameterError(
        f'random must be None, an integer seed in [0, 2**32) or a'
        f' numpy.random.RandomState, got {random!r}', parameter='random', value=random)
  return np.random.RandomState(None if random is None else int(random))


class Task(control.Task):
  """A cx4 task: a seeded random state, reward-coloured materials, and the episode interface."""

  horizon = math.inf  # s, the episode's time limit: `common.environment` sets it

  def __init__(self, random=None):
    """Args: random, an integer seed, a `numpy.random.RandomState`, or None."""
    self._random = random_state(random)
    self._visualize_reward = False

  @property
  def random(self):
    """The task's `numpy.random.RandomState`, the source of every random choice."""
    return self._random

  @property
  def visualize_reward(self):
    return self._visualize_reward

  @visualize_reward.setter
  def visualize_reward(self, value):
    if not isinstance(value, (bool, np.bool_)):
      raise errors.InvalidParameterError(
          f'visualize_reward must be True or False, got {value!r}',
          parameter='visualize_reward', value=value)
    self._visualize_reward = bool(value)

  def set_up(self, physics):
    """Derives what the task needs of the compiled model of `physics`.

    `common.environment` calls it once, before any other method that is given
    the physics; the default derives nothing.
    """
    del physics

  # Every state `state` can name, in the order figures list and colour them.
  states = ()
  # The observations that show the desired goal, which a goal-conditioned form leaves out of
  # its 'observation' (tasks with goals name theirs).
  goal_observations = ()

  @property
  def state(self):
    """The name of the task's current state (a state machine's), or None for a task without."""
    return None

  @property
  def commanded_position(self):
    """The tool-point position (m) the task commands now, or None for a task that commands none."""
    return None

  def success(self, physics):
    """Whether the episode so far has achieved the task."""
    del physics
    return False

  def failure_reason(self, physics):
    """Why the episode has not succeeded, as 'kind: detail' ('' once it has)."""
    del physics
    return ''

  def success_measures(self, physics):
    """Returns the numbers success is judged on, by name (a distance to the goal, ...),
    for every step's info; the default has none."""
    del physics
    return {}

  def episode_metrics(self, physics):
    """Returns the episode's results as plain numbers and strings, with a bool 'success'."""
    return {'success': bool(self.success(physics))}

  def expert_policy(self, physics):
    """Returns the task's packaged expert, `policy(time_step) -> action`, acting on `physics`.

    Raises:
      UnknownNameError: for a task without an expert (the scripted tasks act alone).
    """
    del physics
    raise errors.UnknownNameError(
        f'{type(self).__name__} has no expert policy: the agent variants of pick_place,'
        ' pick_place_friction, stack and sort, and reach and reach_easy have one')

  def action_spec(self, physics):
    return dm_mujoco.action_spec(physics)

  def initialize_episode(self, physics):
    """Subclasses call this last: it sets the first colours."""
    self.after_step(physics)

  def before_step(self, action, physics):
    physics.set_control(action)

  def after_step(self, physics):
    if self._visualize_reward:
      _set_reward_colours(physics, float(np.clip(self.get_reward(physics), 0.0, 1.0)))


class AgentTask(Task):
  """A task an agent acts in, in the action mode its `action` attribute names.

  Subclasses set `action` ('joint' or 'ee_delta') in their constructor and
  start the action mode's episode, `actions.reset(physics)`, the arm in place.

  Its reward is Markov and success pays best (`rewards.paid`): 1 while the task
  succeeds and its shaping, below 1, otherwise; where the episode ends on success
  (`terminate_on_success`) one less, so every step before success costs and success
  costs nothing. Its episode metrics count the steps in success (`success_metrics`).
  """

  _actions = None
  terminate_on_success = False
  reward = 'dense'
  _steps = 0  # control steps of the episode so far
  _success_steps = 0  # of them, the steps that succeeded

  def steps_left(self, physics):
    """Returns the control steps the time limit leaves after the current one."""
    if math.isinf(self.horizon):
      return 0
    return max(0, round((self.horizon - physics.time()) / common.CONTROL_TIMESTEP))

  @property
  def actions(self):
    """The task's action mode (`actions.JointActions` or `actions.EndEffectorDeltaActions`)."""
    return self._actions

  def set_up(self, physics):
    super().set_up(physics)
    self._actions = actions_lib.make(self.action, physics, **self.action_options())

  def action_options(self):
    """Returns the keyword arguments of the task's action mode (`actions.make`)."""
    return {}

  def action_spec(self, physics):
    return self._actions.spec

  def before_step(self, action, physics):
    self._actions.apply(self._actions.check(action), physics)

  def initialize_episode(self, physics):
    super().initialize_episode(physics)
    self._steps = self._success_steps = 0

  def after_step(self, physics):
    """Counts the step, and whether it succeeded."""
    self._steps += 1
    if self.step_success(physics):
      self._success_steps += 1
    super().after_step(physics)

  def step_success(self, physics):
    """Returns whether the step just taken succeeded; a subclass answers from what it
    computed of the step already."""
    return self.success(physics)

  def success_metrics(self):
    """Returns the episode's steps in success: 'any_success', whether a step succeeded (with
    termination the episode ends there), and 'success_fraction', the fraction of its steps
    that did (what a return without termination counts)."""
    steps, success_steps = self._steps, self._success_steps
    return {'any_success': success_steps > 0,
            'success_fraction': success_steps / steps if steps else 0.0}


def _set_reward_colours(physics, reward):
  rgba = physics.model.mat_rgba
  blend = reward ** 4
  for name in _MATERIALS:
    default = physics.model.name2id(name + '_default', 'material')
    highlight = physics.model.name2id(name + '_highlight', 'material')
    rgba[physics.model.name2id(name, 'material')] = (
        blend * rgba[highlight] + (1.0 - blend) * rgba[default])
