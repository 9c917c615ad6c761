"""`move`: the chapter's 21.1 comparison of step, linear and trapezoidal commands.

From rest at [0.3, 0.5, 0.6, 0, 0.2, 0] the tool point is sent 0.2915 m to
start + (0.15, 0.20, 0.15): all at once (step), at constant speed (linear), or
along a trapezoidal velocity profile; the move lasts as long as the trapezoid
takes, and the end point is held for 250 control steps (5 s) after.
"""

import math

from dm_control.rl import control

from cx4_suite import physics as physics_lib
from cx4_suite import trajectory
from cx4_suite import validation
from cx4_suite.tasks import common
from cx4_suite.tasks import segment

START_POSE = (0.3, 0.5, 0.6, 0.0, 0.2, 0.0)  # rad
OFFSET = (0.15, 0.20, 0.15)  # m
HOLD_STEPS = 250  # control steps after the move
IK_ITERATIONS = 200  # the chapter's limit for this experiment
PROFILES = ('step', 'linear', 'trapezoid')
FINAL_ERROR_SUCCESS = 0.001  # m


def move(profile='trapezoid', v_max=0.18, a_max=0.9, random=None, environment_kwargs=None):
  """Returns the 21.1 move: tool point 0.29 m by a step, linear or trapezoid command.

  Args:
    profile: 'step', 'linear' or 'trapezoid'.
    v_max: cruise speed of the trapezoid (m/s); it sets the move's duration.
    a_max: acceleration of the trapezoid (m/s^2).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  validation.choice('profile', profile, PROFILES)
  v_max = validation.positive('v_max', v_max, 2.0)
  a_max = validation.positive('a_max', a_max, 50.0)
  distance = math.dist((0.0, 0.0, 0.0), OFFSET)
  timing = trajectory.trapezoid_profile(distance, v_max, a_max)
  move_steps = max(math.ceil(timing.duration / common.CONTROL_TIMESTEP), 1)
  fraction = _fraction_function(profile, timing, move_steps)
  task = Move(profile, START_POSE, OFFSET, fraction, move_steps, HOLD_STEPS,
              IK_ITERATIONS, random=random)
  return control.Environment(physics_lib.build_physics(), task,
                             control_timestep=common.CONTROL_TIMESTEP,
                             time_limit=task.time_limit(), **(environment_kwargs or {}))


def _fraction_function(profile, timing, move_steps):
  """Returns step index -> commanded progress for `profile`."""
  dt = common.CONTROL_TIMESTEP
  if profile == 'step':
    return lambda step: trajectory.step_sample(step * dt)[0]
  if profile == 'linear':
    return lambda step: trajectory.linear_sample(step * dt, move_steps * dt)[0]
  return lambda step: trajectory.trapezoid_sample(timing, step * dt)[0]


move_step = common.variant(move, 'move_step', 'Returns the 21.1 move with a step command.',
                           fixed=('profile',), profile='step')
move_linear = common.variant(move, 'move_linear',
                             'Returns the 21.1 move with a linear command.',
                             fixed=('profile',), profile='linear')
move_trapezoid = common.variant(move, 'move_trapezoid',
                                'Returns the 21.1 move with a trapezoid command.',
                                fixed=('profile',), profile='trapezoid')


class Move(segment.SegmentTask):
  """The 21.1 move; metrics: peak speed, acceleration and joint speed, final error."""

  def __init__(self, profile, *args, **kwargs):
    super().__init__(*args, **kwargs)
    self.profile = profile

  def episode_metrics(self, physics):
    """Returns peak_speed (m/s), peak_acceleration (m/s^2), peak_joint_speed (rad/s),
    final_error (m), and success (final error under 1 mm)."""
    summary = self.motion_summary()
    metrics = {name: summary[name] for name in
               ('peak_speed', 'peak_acceleration', 'peak_joint_speed', 'final_error')}
    metrics['success'] = summary['final_error'] < FINAL_ERROR_SUCCESS
    return metrics

