"""`reach` and `reach_easy`: bring the tool point to a target (agent tasks).

Every episode draws the target from `random`, anywhere in the randomised
scenes' ring sector (`scenes.SCENE_RADIUS` x `SCENE_ANGLE` around the base axis,
inside the documented workspace, `model.WORKSPACE_*`), TARGET_HEIGHT above the
floor, and, given a `target_distance`, within that distance of where the tool
point starts. Success: the tool point within `tolerance` of the target.
Rewards: `rewards.paid` of `rewards.reach_shaping`, dense (linear in the
distance) or sparse.

The two levels, as dm_control's reacher has easy and hard: `reach`, a 1 cm
tolerance, targets anywhere in the sector (5-30 cm from the start), shaping over
0.5 m and the ee_delta step of `actions.MAX_STEP`; `reach_easy`, a 5 cm tolerance,
targets within 15 cm, shaping over 0.2 m, 2 cm steps and 2 s episodes, where a
uniform random policy succeeds in a fair share of episodes, so an agent meets
success while it explores.
"""

import math

import numpy as np

from cx4_suite import errors
from cx4_suite import failures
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
TOLERANCE = 0.01  # m, reach's success distance
MAX_TOLERANCE = 0.1  # m
MAX_TARGET_DRAWS = 1000  # targets drawn for one episode before a target_distance is refused
# reach_easy: targets this near the start, this tolerance, this step, this episode length.
EASY = dict(tolerance=0.05, target_distance=0.15, shaping_range=0.2, action='ee_delta',
            action_scale=0.02, time_limit=2.0)
MAX_SHAPING_RANGE = 2.0  # m


def reach(action='joint', reward='dense', terminate_on_success=True, tolerance=TOLERANCE,
          target_distance=None, shaping_range=rewards.TARGET_RANGE,
          action_scale=actions_lib.MAX_STEP, time_limit=TIME_LIMIT, scene=(), random=None,
          environment_kwargs=None):
  """Returns the reach task: the tool point to a random target, tool axis down.

  Args:
    action: 'joint' or 'ee_delta' (see `tasks.actions`).
    reward: 'dense' or 'sparse' (see `rewards.reach_shaping`).
    terminate_on_success: whether the episode ends once the target is reached.
    tolerance: m, the tool point's largest distance from the target that succeeds,
      in (0, 0.1].
    target_distance: m, the largest distance of a target from where the tool point
      starts (None: anywhere in the sector); above `tolerance`.
    shaping_range: m from the target at which the dense shaping falls to 0
      (`rewards.reach_shaping`), above `tolerance` and at most 2.
    action_scale: m the ee_delta reference moves per control step along each axis at a
      full action, within `actions.MAX_STEP_RANGE` (0.001-0.05); ee_delta only.
    time_limit: episode length (s), a whole number of 0.02 s control steps.
    scene: composers (or their dicts).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  validation.choice('action', action, actions_lib.MODES)
  validation.choice('reward', reward, rewards.REWARDS)
  tolerance = validation.positive('tolerance', tolerance, MAX_TOLERANCE)
  if target_distance is not None:
    target_distance = validation.number_in_range(
        'target_distance', target_distance, tolerance, scenes.SCENE_RADIUS[1] * 2)
  shaping_range = validation.number_in_range('shaping_range', shaping_range, tolerance,
                                             MAX_SHAPING_RANGE)
  action_scale = validation.number_in_range('action_scale', action_scale,
                                            *actions_lib.MAX_STEP_RANGE, low_inclusive=True)
  if action == 'joint' and action_scale != actions_lib.MAX_STEP:
    raise errors.InvalidParameterError(
        f"action_scale={action_scale!r} sets the ee_delta step: with action='joint' the actions"
        f' are joint targets; pass action=\'ee_delta\', or leave action_scale at its default'
        f' {actions_lib.MAX_STEP!r}', parameter='action_scale', value=action_scale)
  task = Reach(action, reward, validation.boolean('terminate_on_success', terminate_on_success),
               tolerance=tolerance, target_distance=target_distance,
               shaping_range=shaping_range, action_scale=action_scale, random=random)
  physics = common.build_physics((), scene)
  return common.environment(physics, task, common.time_limit(time_limit), environment_kwargs)


reach_easy = common.variant(
    reach, 'reach_easy',
    'Returns reach at the easy level: a 5 cm tolerance, targets within 15 cm, 2 cm steps.',
    **EASY)


class Reach(base.AgentTask):
  """Bring the tool point to the target."""

  tool_axis = model.TOP_DOWN_AXIS
  # The observations that show the target: the goal-conditioned form leaves them out of its
  # 'observation', its 'desired_goal' being the target.
  goal_observations = ('end_effector_to_target', 'target_position')

  def __init__(self, action='joint', reward='dense', terminate_on_success=True,
               tolerance=TOLERANCE, target_distance=None, shaping_range=rewards.TARGET_RANGE,
               action_scale=actions_lib.MAX_STEP, random=None):
    super().__init__(random=random)
    self.action = action
    self.reward = reward
    self.terminate_on_success = terminate_on_success
    self.tolerance = tolerance
    self.target_distance = target_distance
    self.shaping_range = shaping_range
    self.action_scale = action_scale
    self.target = np.zeros(3)

  def set_up(self, physics):
    """Refuses a `target_distance` within which no point of the sector lies (a grid of it,
    at the tool point's start) beyond the tolerance: no episode could draw its target."""
    super().set_up(physics)
    if self.target_distance is None:
      return
    common.start_arm(physics, physics.home_arm_pose(), 0.0)
    physics.forward()
    start = physics.end_effector_position()
    for x, y in scenes.scene_points():
      for z in np.linspace(*TARGET_HEIGHT, 5):
        if self.tolerance < np.linalg.norm([x, y, z] - start) <= self.target_distance:
          return
    raise errors.InvalidParameterError(
        f'target_distance={self.target_distance!r}: no target of the sector lies within it of'
        f' the start {np.round(start, 4).tolist()} m and beyond the tolerance {self.tolerance:g}'
        f' m (the nearest lie about 0.05 m away)', parameter='target_distance',
        value=self.target_distance)

  def action_options(self):
    return {'max_step': self.action_scale} if self.action == 'ee_delta' else {}

  def initialize_episode(self, physics):
    common.start_arm(physics, physics.home_arm_pose(), 0.0)
    physics.forward()
    self.target = self._draw_target(physics.end_effector_position())
    self._actions.reset(physics)
    super().initialize_episode(physics)

  def _draw_target(self, start):
    """Returns a target drawn with `random`: in the sector, and with a `target_distance`
    farther than the tolerance from `start` and within that distance of it."""
    for _ in range(MAX_TARGET_DRAWS):
      radius, angle = scenes.sample_polar(self.random)
      target = model.workspace_point(radius, angle, self.random.uniform(*TARGET_HEIGHT))
      if self.target_distance is None:
        return target
      if self.tolerance < np.linalg.norm(target - start) <= self.target_distance:
        return target
    raise errors.InvalidParameterError(
        f'target_distance={self.target_distance!r}: no target of the sector lies within it of'
        f' the start {np.round(start, 4).tolist()} m and beyond the tolerance {self.tolerance:g}'
        f' m ({MAX_TARGET_DRAWS} drawn)', parameter='target_distance',
        value=self.target_distance)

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

  def _paid(self, distance):
    shaping = rewards.reach_shaping(self.reward, distance, self.shaping_range)
    return rewards.paid(distance < self.tolerance, shaping, self.terminate_on_success)

  def get_reward(self, physics):
    return self._paid(self.distance(physics))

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
    """Returns what `compute_reward` needs besides the goals: nothing (the reward is a
    function of the two positions)."""
    del physics
    return {}

  def compute_reward(self, achieved_goal, desired_goal, info):
    """Returns the reward of achieved and desired goals, (3,) or (n, 3) (a float or an (n,)
    array): equal to the step's reward for its own goals. `info` is not needed."""
    del info
    distance = np.linalg.norm(np.asarray(achieved_goal, float) - np.asarray(desired_goal, float),
                              axis=-1)
    if np.ndim(distance) == 0:
      return self._paid(float(distance))
    return np.array([self._paid(float(d)) for d in distance])

  def get_termination(self, physics):
    if self.terminate_on_success and self.success(physics):
      return 0.0
    return None

  def success(self, physics):
    return self.distance(physics) < self.tolerance

  def failure_reason(self, physics):
    if self.success(physics):
      return ''
    return failures.reason(failures.OFF_GOAL if self.steps_left(physics) else failures.TIMEOUT,
                           f'the tool point ends {self.distance(physics):.4f} m from the target'
                           f' (allowed {self.tolerance:g})')

  def episode_metrics(self, physics):
    return {'success': self.success(physics), 'final_distance': self.distance(physics),
            'failure_reason': self.failure_reason(physics), **self.success_metrics()}

  def expert_policy(self, physics):
    return experts.ReachExpert(self, physics)
