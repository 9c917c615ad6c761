"""`hold`: keep the arm at its home pose; an agent task in either action mode."""

import numpy as np

from cx4_suite import composers
from cx4_suite import failures
from cx4_suite import model
from cx4_suite import validation
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import base
from cx4_suite.tasks import common
from cx4_suite.tasks import rewards

TIME_LIMIT = 5.0  # s
SUCCESS_ERROR = 0.01  # rad, mean joint error at the end of a successful episode


def hold(kp=model.ARM_KP, action='joint', time_limit=TIME_LIMIT, scene=(), random=None,
         environment_kwargs=None):
  """Returns the hold task: reward 1 within 0.01 rad, else 1 - mean arm joint error / 0.5 rad
  (at least 0).

  Args:
    kp: position gain of the six arm servos (N m/rad): `set_arm_kp(kp)`.
    action: 'joint' or 'ee_delta' (see `tasks.actions`).
    time_limit: episode length (s), a whole number of 0.02 s control steps.
    scene: composers (or their dicts) applied after `set_arm_kp(kp)`.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  with validation.renamed('kp'):
    edits = [composers.set_arm_kp(kp)]
  validation.choice('action', action, actions_lib.MODES)
  physics = common.build_physics(edits, scene)
  return common.environment(physics, Hold(action, random=random), common.time_limit(time_limit),
                            environment_kwargs)


class Hold(base.AgentTask):
  """Hold the home pose, the fingers closed."""

  def __init__(self, action='joint', random=None):
    super().__init__(random=random)
    self.action = action
    self._home = None

  def set_up(self, physics):
    super().set_up(physics)
    self._home = physics.home_arm_pose()

  def initialize_episode(self, physics):
    common.start_arm(physics, self._home, 0.0)
    physics.forward()
    self._actions.reset(physics)
    super().initialize_episode(physics)

  def get_observation(self, physics):
    """Returns the robot and the action mode's references (`ee_delta`), in the alphabetical
    order of the names."""
    obs = common.robot_observations(physics)
    obs.update(self._actions.observations())
    return dict(sorted(obs.items()))

  def success_measures(self, physics):
    """Returns the error success is judged on: the mean arm joint error (rad)."""
    return {'joint_error': self.joint_error(physics)}

  def joint_error(self, physics):
    """Returns the mean absolute arm joint error from the home pose (rad)."""
    return float(np.mean(np.abs(physics.arm_joint_positions() - self._home)))

  def get_reward(self, physics):
    """Returns `rewards.paid` of the mean arm joint error: 1 within SUCCESS_ERROR, else
    `rewards.hold_shaping` (the episode does not end on success)."""
    error = self.joint_error(physics)
    return rewards.paid(error < SUCCESS_ERROR, rewards.hold_shaping(error), False)

  def success(self, physics):
    return self.joint_error(physics) < SUCCESS_ERROR

  def failure_reason(self, physics):
    if self.success(physics):
      return ''
    return failures.reason(
        failures.OFF_GOAL, f'the arm ends {self.joint_error(physics):.4f} rad from the home pose'
                           f' on average (allowed {SUCCESS_ERROR:g})')

  def episode_metrics(self, physics):
    """Returns the mean joint error (rad) and success (under 0.01 rad)."""
    return {'joint_error': self.joint_error(physics), 'success': self.success(physics),
            **self.success_metrics()}
