"""`move`: the chapter's 21.1 comparison of step, linear and trapezoidal commands.

From rest at [0.3, 0.5, 0.6, 0, 0.2, 0] the tool point is sent 0.2915 m to
start + (0.15, 0.20, 0.15) along a profile of `trajectory.PROFILES`: all at once
(step), at constant speed (linear), along the trapezoid, or along the quintic,
smoothstep or jerk-limited S-curve. As in the chapter, the move phase lasts as
long as the trapezoid with the same limits takes (a profile that needs longer
takes its own time), the linear command is spread over that whole phase, and
the end point is held for 250 control steps (5 s) after.
"""

import numpy as np

from cx4_suite import failures
from cx4_suite import motion
from cx4_suite.tasks import common
from cx4_suite.tasks import segment

START_POSE = (0.3, 0.5, 0.6, 0.0, 0.2, 0.0)  # rad, the chapter's 21.1 start
OFFSET = (0.15, 0.20, 0.15)  # m
HOLD_STEPS = 250  # control steps after the move
IK_ITERATIONS = 200  # the chapter's limit for this experiment
MAX_FINAL_ERROR = 0.001  # m: the largest final error a success allows


def move(profile='trapezoid', v_max=motion.MOVE_V_MAX, a_max=motion.A_MAX, j_max=motion.J_MAX,
         scene=(), random=None, environment_kwargs=None):
  """Returns the 21.1 move: tool point 0.29 m by a step, linear, trapezoid or other command.

  Args:
    profile: a name of `trajectory.PROFILES`.
    v_max: speed limit (m/s); with a_max it sets the trapezoid's duration.
    a_max: acceleration limit (m/s^2).
    j_max: jerk limit (m/s^3), for the profiles that limit jerk.
    scene: composers (or their dicts) that change the model.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  profile = motion.check_profile(profile)
  limits = motion.check_limits(v_max, a_max, j_max)
  trapezoid = motion.Segment(np.zeros(3), OFFSET, 'trapezoid', limits, common.CONTROL_TIMESTEP)
  duration = trapezoid.n_steps * common.CONTROL_TIMESTEP if profile == 'linear' else None
  own = motion.Segment(np.zeros(3), OFFSET, profile, limits, common.CONTROL_TIMESTEP, duration)
  move_steps = max(trapezoid.n_steps, own.n_steps)
  task = Move(profile, START_POSE, OFFSET, profile, limits, duration, move_steps, HOLD_STEPS,
              IK_ITERATIONS, random=random)
  physics = common.build_physics((), scene)
  return common.environment(physics, task, task.time_limit(), environment_kwargs)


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

  def __init__(self, profile_name, *args, **kwargs):
    super().__init__(*args, **kwargs)
    self.profile = profile_name

  def success(self, physics):
    """Whether the tool point ended within MAX_FINAL_ERROR of the end point."""
    del physics
    return self.motion_summary()['final_error'] < MAX_FINAL_ERROR

  def failure_reason(self, physics):
    if self.success(physics):
      return ''
    return failures.reason(
        failures.OFF_GOAL, f'the tool point ended {self.motion_summary()["final_error"] * 1000:.2f}'
                           f' mm from the end point (allowed {MAX_FINAL_ERROR * 1000:g} mm)')

  def episode_metrics(self, physics):
    """Returns peak_speed (m/s), peak_acceleration (m/s^2), peak_joint_speed (rad/s),
    final_error (m), and success (final error under 1 mm)."""
    summary = self.motion_summary()
    metrics = {name: summary[name] for name in
               ('peak_speed', 'peak_acceleration', 'peak_joint_speed', 'final_error')}
    metrics['success'] = self.success(physics)
    return metrics
