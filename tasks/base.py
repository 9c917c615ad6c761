"""The base of the cx4 tasks: dm_control.suite's `base.Task` contract, without its import.

Importing `dm_control.suite` imports every domain of dm_control's own suite
(scipy among them): about 60 MB and 0.9 s in every process, sweep workers
included. This class keeps the same contract: `random`, `visualize_reward`
(the self/effector/target materials blend towards their _highlight variants
as the reward rises, reward ** 4, as in dm_control), the action spec of the
physics' actuators, and `before_step` writing the action to the controls.
"""

import numpy as np
from dm_control.mujoco import engine
from dm_control.rl import control

from cx4_suite import errors

_MATERIALS = ('self', 'effector', 'target')
SEED_LIMIT = 2 ** 32  # numpy.random.RandomState takes seeds below this


class Task(control.Task):
  """A dm_control task with a seeded random state and reward-coloured materials."""

  def __init__(self, random=None):
    """Args: random, an integer seed, a `numpy.random.RandomState`, or None."""
    if not isinstance(random, np.random.RandomState):
      if random is not None and (isinstance(random, bool) or not isinstance(random, int)
                                 or not 0 <= random < SEED_LIMIT):
        raise errors.InvalidParameterError(
            f'random must be None, an integer seed in [0, 2**32) or a'
            f' numpy.random.RandomState, got {random!r}')
      random = np.random.RandomState(random)
    self._random = random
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
    if not isinstance(value, bool):
      raise ValueError(f'visualize_reward must be a bool, got {value!r}')
    self._visualize_reward = value

  def action_spec(self, physics):
    return engine.action_spec(physics)

  def initialize_episode(self, physics):
    """Subclasses call this last: it sets the colours for the first observation."""
    self.after_step(physics)

  def before_step(self, action, physics):
    physics.set_control(action)

  def after_step(self, physics):
    if self._visualize_reward:
      _set_reward_colours(physics, float(np.clip(self.get_reward(physics), 0.0, 1.0)))


def _set_reward_colours(physics, reward):
  rgba = physics.model.mat_rgba
  blend = reward ** 4
  for name in _MATERIALS:
    default = physics.model.name2id(name + '_default', 'material')
    highlight = physics.model.name2id(name + '_highlight', 'material')
    rgba[physics.model.name2id(name, 'material')] = (
        blend * rgba[highlight] + (1.0 - blend) * rgba[default])
