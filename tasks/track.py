"""`track`: the chapter's 21.6 tracking error against the servos' kp and the speed.

From rest at the start pose [0, 0.52, 0.26, 0, 0.79, 0] the tool point follows a
trapezoidal profile 0.3 m along +X, then the end point is held for 60 control
steps (1.2 s).
"""

import math

from dm_control.rl import control

from cx4_suite import composers
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import trajectory
from cx4_suite import validation
from cx4_suite.ik import MAX_ITERATIONS
from cx4_suite.tasks import common
from cx4_suite.tasks import segment

OFFSET = (0.3, 0.0, 0.0)  # m
A_MAX = 0.9  # m/s^2
HOLD_STEPS = 60  # control steps after the move
FINAL_ERROR_SUCCESS = 1.0  # mm


def track(kp=800.0, v_max=0.07, random=None, environment_kwargs=None):
  """Returns the 21.6 tracking test: 0.3 m along +X at v_max with servo gain kp.

  Args:
    kp: position gain of the six arm servos (N m/rad).
    v_max: cruise speed of the trapezoid (m/s).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  physics = physics_lib.build_physics([composers.set_arm_kp(kp)])
  v_max = validation.positive('v_max', v_max, 2.0)
  timing = trajectory.trapezoid_profile(math.dist((0.0, 0.0, 0.0), OFFSET), v_max, A_MAX)
  move_steps = max(math.ceil(timing.duration / common.CONTROL_TIMESTEP), 1)

  def fraction(step):
    return trajectory.trapezoid_sample(timing, step * common.CONTROL_TIMESTEP)[0]

  task = Track(model.START_POSE, OFFSET, fraction, move_steps, HOLD_STEPS,
               MAX_ITERATIONS, random=random)
  return control.Environment(physics, task, control_timestep=common.CONTROL_TIMESTEP,
                             time_limit=task.time_limit(), **(environment_kwargs or {}))


class Track(segment.SegmentTask):
  """The 21.6 tracking test; metrics in mm."""

  def episode_metrics(self, physics):
    """Returns max_tracking_error_mm (worst during the move), final_error_mm, success
    (final error under 1 mm)."""
    summary = self.motion_summary()
    final_mm = 1000.0 * summary['final_error']
    return {'max_tracking_error_mm': 1000.0 * summary['max_tracking_error'],
            'final_error_mm': final_mm,
            'success': final_mm < FINAL_ERROR_SUCCESS}
