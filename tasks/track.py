"""`track`: the chapter's 21.6 tracking error against the servos' kp and the speed.

From rest at the home pose [0, 0.52, 0.26, 0, 0.79, 0] the tool point follows a
profile (the chapter's trapezoid) 0.3 m along +X, then the end point is held
for 60 control steps (1.2 s).
"""

import numpy as np

from cx4_suite import composers
from cx4_suite import failures
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import motion
from cx4_suite import validation
from cx4_suite.tasks import common
from cx4_suite.tasks import segment

OFFSET = (0.3, 0.0, 0.0)  # m
HOLD_STEPS = 60  # control steps after the move
MAX_FINAL_ERROR_MM = 1.0  # the largest final error a success allows, in the metric's mm


def track(kp=model.ARM_KP, v_max=motion.V_MAX, profile='trapezoid', a_max=motion.A_MAX,
          j_max=motion.J_MAX, scene=(), random=None, environment_kwargs=None):
  """Returns the 21.6 tracking test: 0.3 m along +X at v_max with servo gain kp.

  Args:
    kp: position gain of the six arm servos (N m/rad): `set_arm_kp(kp)`.
    v_max: speed limit of the profile (m/s), in `motion.V_MAX_RANGE` (0.01-2).
    profile: a name of `trajectory.PROFILES`.
    a_max: acceleration limit (m/s^2), in `motion.A_MAX_RANGE` (0.05-50). j_max: jerk limit
      (m/s^3), in `motion.J_MAX_RANGE` (0.5-5000).
    scene: composers (or their dicts) applied after `set_arm_kp(kp)`.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  with validation.renamed('kp'):
    edits = [composers.set_arm_kp(kp)]
  physics = common.build_physics(edits, scene)
  profile = motion.check_profile(profile)
  limits = motion.check_limits(v_max, a_max, j_max)
  move_steps = motion.Segment(np.zeros(3), OFFSET, profile, limits,
                              common.CONTROL_TIMESTEP).n_steps
  task = Track(None, OFFSET, profile, limits, None, move_steps, HOLD_STEPS, ik.MAX_ITERATIONS,
               random=random)
  return common.environment(physics, task, task.time_limit(), environment_kwargs)


class Track(segment.SegmentTask):
  """The 21.6 tracking test; metrics in mm."""

  def success(self, physics):
    """Whether the tool point ended within MAX_FINAL_ERROR_MM mm of the end point."""
    del physics
    return 1000.0 * self.motion_summary()['final_error'] < MAX_FINAL_ERROR_MM

  def failure_reason(self, physics):
    if self.success(physics):
      return ''
    return failures.reason(
        failures.OFF_GOAL, f'the tool point ended {self.motion_summary()["final_error"] * 1000:.2f}'
                           f' mm from the end point (allowed {MAX_FINAL_ERROR_MM:g} mm)')

  def episode_metrics(self, physics):
    """Returns max_tracking_error_mm (worst during the move), final_error_mm, success
    (final error under 1 mm)."""
    summary = self.motion_summary()
    return {'max_tracking_error_mm': 1000.0 * summary['max_tracking_error'],
            'final_error_mm': 1000.0 * summary['final_error'],
            'success': self.success(physics)}
