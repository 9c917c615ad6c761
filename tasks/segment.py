"""Following one straight Cartesian segment through position-only IK (21.1, 21.6).

The chapter's experiments start the arm at rest in a given pose, command the
tool point along a segment with a chosen timing, solve IK every control step, and
keep commanding the end point for a while after. Each IK solve starts from the
previous solution (the chapter starts from the measured joints: on our model that
lets the null-space pull drift behind the servo's lag and leaves 2.1 mm of final
error after a step command; see REPRODUCTION.md).
"""

import collections

import numpy as np

from cx4_suite import ik
from cx4_suite import motion
from cx4_suite.tasks import base
from cx4_suite.tasks import common

TRACKING_TOLERANCE = 0.002  # m, tool point to commanded point for full reward
TRACKING_MARGIN = 0.05  # m, over which the reward falls off
MOVING, HOLDING = 'MOVE', 'HOLD'


class SegmentTask(base.Task):
  """Move the tool point from its start to `start + offset` along a timed segment."""

  def __init__(self, start_pose, offset, profile, limits, duration, move_steps, hold_steps,
               ik_iterations, random=None):
    """Args:
      start_pose: the six arm joint angles at rest at the start (rad), or None for
        the model's home pose.
      offset: the segment's vector from the start tool position (m).
      profile: a name of `trajectory.PROFILES`.
      limits: (v_max, a_max, j_max) of the profile.
      duration: None for the profile's shortest duration within the limits, or its
        duration (s).
      move_steps: control steps the motion phase lasts (at least the profile's).
      hold_steps: control steps after the motion, commanding the end point.
      ik_iterations: the IK's iteration limit per control step.
      random: seed or `numpy.random.RandomState`.
    """
    super().__init__(random=random)
    self._start_pose = None if start_pose is None else np.asarray(start_pose, dtype=float)
    self._offset = np.asarray(offset, dtype=float)
    self._profile = profile
    self._limits = limits
    self._duration = duration
    self.move_steps = move_steps
    self.total_steps = move_steps + hold_steps
    self._ik_iterations = ik_iterations
    self._ik = None
    self._segment = None
    self.start_position = np.zeros(3)  # m, set when an episode starts
    self.end_position = np.zeros(3)
    self._commanded = np.zeros(3)
    self._step = 0
    self._positions = []
    self._joint_speeds = []
    self._tracking_errors = []

  @property
  def commanded_position(self):
    """The tool-point position (m) commanded at the last step."""
    return self._commanded

  @property
  def state(self):
    """'MOVE' while the commanded point travels, 'HOLD' after."""
    return MOVING if self._step <= self.move_steps else HOLDING

  def initialize_episode(self, physics):
    if self._ik is None:
      self._ik = ik.TrackingSolver(ik.arm_solver(physics, max_iterations=self._ik_iterations),
                                   predict=False)
    pose = physics.home_arm_pose() if self._start_pose is None else self._start_pose
    common.start_arm(physics, pose, 0.0)
    physics.forward()
    self.start_position = physics.end_effector_position()
    self.end_position = self.start_position + self._offset
    self._commanded = self.start_position.copy()
    self._segment = motion.Segment(self.start_position, self._offset, self._profile,
                                   self._limits, common.CONTROL_TIMESTEP, self._duration)
    self._ik.reset(pose)
    super().initialize_episode(physics)
    # After the base class, whose colour update runs `after_step` once.
    self._step = 0
    self._positions = [self.start_position]
    self._joint_speeds = []
    self._tracking_errors = []

  def action_spec(self, physics):
    return common.NO_ACTION

  def before_step(self, action, physics):
    common.check_action(action, common.NO_ACTION)
    self._commanded = self._segment.position(self._step)
    physics.set_arm_targets(self._ik.solve(self._commanded).joint_positions)

  def after_step(self, physics):
    position = physics.end_effector_position()
    self._positions.append(position)
    self._joint_speeds.append(float(np.max(np.abs(physics.arm_joint_velocities()))))
    if self._step <= self.move_steps:
      self._tracking_errors.append(float(np.linalg.norm(position - self._commanded)))
    self._step += 1
    super().after_step(physics)

  def get_observation(self, physics):
    obs = collections.OrderedDict()
    obs['joint_positions'] = physics.arm_joint_positions().copy()
    obs['joint_velocities'] = physics.arm_joint_velocities().copy()
    obs['end_effector_position'] = physics.end_effector_position()
    obs['commanded_position'] = self._commanded.copy()
    obs['end_position'] = self.end_position.copy()
    return obs

  def get_reward(self, physics):
    error = float(np.linalg.norm(physics.end_effector_position() - self._commanded))
    return common.gaussian_tolerance(error, TRACKING_TOLERANCE, TRACKING_MARGIN)

  def time_limit(self):
    """Returns a time limit (s) one control step past the planned end: a safety net,
    since the episode ends through `get_termination` after `total_steps`."""
    return (self.total_steps + 1) * common.CONTROL_TIMESTEP

  def get_termination(self, physics):
    if self._step >= self.total_steps:
      return 1.0
    return None

  def motion_summary(self):
    """Returns peak speed, peak acceleration, peak joint speed, worst tracking and final error.

    Speeds and accelerations are finite differences of the tool point sampled
    once per control step, as the chapter measures them.
    """
    positions = np.array(self._positions)
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / common.CONTROL_TIMESTEP
    accelerations = np.abs(np.diff(speeds)) / common.CONTROL_TIMESTEP
    return {
        'peak_speed': float(np.max(speeds, initial=0.0)),
        'peak_acceleration': float(np.max(accelerations, initial=0.0)),
        'peak_joint_speed': float(max(self._joint_speeds, default=0.0)),
        'max_tracking_error': float(max(self._tracking_errors, default=0.0)),
        'final_error': float(np.linalg.norm(positions[-1] - self.end_position)),
    }
