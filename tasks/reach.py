"""`reach`: bring the tool point to a target drawn in the top-down workspace (an agent task).

Every episode draws the target from `random`: anywhere in the randomised
scenes' ring sector (`scenes.SCENE_RADIUS` x `SCENE_ANGLE` around the base axis,
inside the documented workspace, `model.WORKSPACE_*`), TARGET_HEIGHT above the
floor. Success: the tool point within SUCCESS_DISTANCE of the target. Rewards:
dense or sparse, `rewards.reach`.
"""

import math

import numpy as np

from cx4_suite import model
from cx4_suite import validation
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import base
from cx4_suite.tasks import common
from cx4_suite.tasks import experts
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

TIME_LIMIT = 6.0  # s: about twice the expert's longest episode over seeds 0-49 (README)
TARGET_HEIGHT = (0.04, 0.14)  # m above the floor
SUCCESS_DISTANCE = 0.01  # m


def reach(action='joint', reward='dense', terminate_on_success=True, time_limit=TIME_LIMIT,
          scene=(), random=None, environment_kwargs=None):
  """Returns the reach task: the tool point to a random target, tool axis down.

  Args:
    action: 'joint' or 'ee_delta' (see `tasks.actions`).
    reward: 'dense' or 'sparse'.
    terminate_on_success: whether the episode ends once the target is reached.
    time_limit: episode length (s), a whole number of 0.02 s control steps.
    scene: composers (or their dicts).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  validation.choice('action', action, actions_lib.MODES)
  validation.choice('reward', reward, rewards.REWARDS)
  task = Reach(action, reward, validation.boolean('terminate_on_success', terminate_on_success),
               random=random)
  physics = common.build_physics((), scene)
  return common.environment(physics, task, common.time_limit(time_limit), environment_kwargs)


class Reach(base.AgentTask):
  """Bring the tool point to the target."""

  tool_axis = model.TOP_DOWN_AXIS

  def __init__(self, action='joint', reward='dense', terminate_on_success=True, random=None):
    super().__init__(random=random)
    self.action = action
    self.reward = reward
    self.terminate_on_success = terminate_on_success
    self.target = np.zeros(3)

  def initialize_episode(self, physics):
    radius, angle = scenes.sample_polar(self.random)
    self.target = model.workspace_point(radius, angle, self.random.uniform(*TARGET_HEIGHT))
    common.start_arm(physics, physics.home_arm_pose(), 0.0)
    physics.forward()
    self._actions.reset(physics)
    super().initialize_episode(physics)

  def distance(self, physics):
    """Returns the distance (m) from the tool point to the target."""
    x, y, z = (physics.views.end_effector_position - self.target).tolist()
    return math.sqrt(x * x + y * y + z * z)

  def get_observation(self, physics):
    """Returns the robot, the tool point's velocity, the target, and the action mode's
    references (`ee_delta`), in the alphabetical order of the names."""
    obs = common.robot_observations(physics)
    obs['end_effector_velocity'] = physics.end_effector_velocity()
    obs['target_position'] = self.target.copy()
    obs['end_effector_to_target'] = self.target - obs['end_effector_position']
    obs.update(self._actions.observations())
    return dict(sorted(obs.items()))

  def get_reward(self, physics):
    distance = self.distance(physics)
    if distance < SUCCESS_DISTANCE:
      return 1.0 + self.success_bonus(physics)
    return rewards.reach(self.reward, distance, SUCCESS_DISTANCE)

  def success_measures(self, physics):
    """Returns the distance success is judged on: the tool point's from the target (m)."""
    return {'distance': self.distance(physics)}

  def achieved_goal(self, physics):
    """Returns the goal-conditioned form's achieved goal: the tool point (m)."""
    return physics.end_effector_position()

  def desired_goal(self, physics):
    """Returns the goal-conditioned form's desired goal: the target (m)."""
    del physics
    return self.target.copy()

  def goal_info(self, physics):
    """Returns what `compute_reward` needs besides the goals: the steps the time limit leaves
    (a success's bonus)."""
    return {'steps_left': self.steps_left(physics)}

  def compute_reward(self, achieved_goal, desired_goal, info):
    """Returns the reward of achieved and desired goals, (3,) or (n, 3), with the `goal_info`
    of each step (one dict, or n of them): equal to the step's reward for its own goals."""
    distance = np.linalg.norm(np.asarray(achieved_goal, float) - np.asarray(desired_goal, float),
                              axis=-1)
    infos = [info] if isinstance(info, dict) else list(info)
    steps_left = self.recorded_bonuses(infos)
    if np.ndim(distance) == 0:
      return rewards.reach(self.reward, float(distance), SUCCESS_DISTANCE, steps_left[0])
    return np.array([rewards.reach(self.reward, float(d), SUCCESS_DISTANCE, n)
                     for d, n in zip(distance, steps_left)])

  def get_termination(self, physics):
    if self.terminate_on_success and self.success(physics):
      return 0.0
    return None

  def success(self, physics):
    return self.distance(physics) < SUCCESS_DISTANCE

  def failure_reason(self, physics):
    if self.success(physics):
      return ''
    kind = 'off_goal' if self.steps_left(physics) else 'timeout'
    return (f'{kind}: the tool point ends {self.distance(physics):.4f} m from the target'
            f' (allowed {SUCCESS_DISTANCE:g})')

  def episode_metrics(self, physics):
    return {'success': self.success(physics), 'final_distance': self.distance(physics),
            'failure_reason': self.failure_reason(physics)}

  def expert_policy(self, physics):
    return experts.ReachExpert(self, physics)

