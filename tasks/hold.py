"""`hold`: keep the arm at its start pose; the action is the eight servo targets."""

import collections

import numpy as np
from dm_control.rl import control

from cx4_suite import composers
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import validation
from cx4_suite.tasks import base
from cx4_suite.tasks import common

TIME_LIMIT = 5.0  # s
ERROR_SCALE = 0.5  # rad: a mean joint error this large or larger gives reward 0


def hold(kp=800.0, time_limit=TIME_LIMIT, random=None, environment_kwargs=None):
  """Returns the hold task: reward = 1 - mean arm joint error / 0.5 rad, floored at 0.

  Args:
    kp: position gain of the six arm servos (N m/rad).
    time_limit: episode length (s).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  physics = physics_lib.build_physics([composers.set_arm_kp(kp)])
  time_limit = validation.positive('time_limit', time_limit)
  return control.Environment(physics, Hold(random=random),
                             control_timestep=common.CONTROL_TIMESTEP,
                             time_limit=time_limit, **(environment_kwargs or {}))


class Hold(base.Task):
  """Hold the chapter's start pose."""

  def initialize_episode(self, physics):
    common.start_arm(physics, model.START_POSE, 0.0)
    super().initialize_episode(physics)

  def before_step(self, action, physics):
    super().before_step(common.check_action(action, self.action_spec(physics)), physics)

  def get_observation(self, physics):
    obs = collections.OrderedDict()
    obs['joint_positions'] = physics.joint_positions()
    obs['joint_velocities'] = physics.joint_velocities()
    obs['end_effector_position'] = physics.end_effector_position()
    return obs

  def joint_error(self, physics):
    """Returns the mean absolute arm joint error from the start pose (rad)."""
    return float(np.mean(np.abs(physics.arm_joint_positions() - model.START_POSE)))

  def get_reward(self, physics):
    return max(0.0, 1.0 - self.joint_error(physics) / ERROR_SCALE)

  def episode_metrics(self, physics):
    """Returns the episode's results as plain numbers."""
    return {'joint_error': self.joint_error(physics), 'success': self.joint_error(physics) < 0.01}
