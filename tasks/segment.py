"""Following one straight Cartesian segment through position-only IK (21.1, 21.6).

The chapter's experiments start the arm at rest in a given pose, command the
tool point along a segment with a chosen timing, follow it through IK (solved
at knots along the segment, the joints interpolated in between: see
`follower.IkFollower`), and keep commanding the end point for a while after. Each IK
solve starts from the previous solution, not from the measured joints as the
chapter's does (REPRODUCTION.md compares the two).
"""

import numpy as np

from cx4_suite import follower
from cx4_suite import ik
from cx4_suite import motion
from cx4_suite.tasks import base
from cx4_suite.tasks import common
from cx4_suite.tasks import rewards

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
      ik_iterations: the IK's iteration limit per solve.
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
    self._follower = None
    self._segment = None
    self.start_position = np.zeros(3)  # m, set when an episode starts
    self.end_position = np.zeros(3)
    self._commanded = np.zeros(3)
    self._commands = np.zeros((self.total_steps + 1, 3))  # m, each step's command, made anew
    self._step = 0
    # Recorded every step, the metrics computed from them at the end.
    self._positions = np.zeros((self.total_steps + 1, 3))  # m, after the reset and each step
    self._joint_velocities = np.zeros((self.total_steps, 6))  # rad/s, after each step

  @property
  def commanded_position(self):
    """The tool-point position (m) commanded at the last step."""
    return self._commanded

  @property
  def follower(self):
    """The `follower.IkFollower` that turns the commands into joint targets."""
    return self._follower

  states = (MOVING, HOLDING)

  @property
  def state(self):
    """'MOVE' while the commanded point travels, 'HOLD' after."""
    return MOVING if self._step <= self.move_steps else HOLDING

  def set_up(self, physics):
    super().set_up(physics)
    self._follower = follower.IkFollower(
        ik.arm_solver(physics, max_iterations=self._ik_iterations), tool_axis=None)

  def initialize_episode(self, physics):
    pose = physics.home_arm_pose() if self._start_pose is None else self._start_pose
    common.start_arm(physics, pose, 0.0)
    physics.forward()
    self.start_position = physics.end_effector_position()
    self.end_position = self.start_position + self._offset
    self._segment = motion.Segment(self.start_position, self._offset, self._profile,
                                   self._limits, common.CONTROL_TIMESTEP, self._duration)
    # The whole episode's commands and the motion's joint targets are known now.
    self._commands = self._segment.positions(self.total_steps + 1)
    self._commanded = self._commands[0]
    self._follower.reset(pose)
    self._follower.follow_segment(self._segment, None)
    self._step = 0
    super().initialize_episode(physics)
    # After the base class, whose colour update runs `after_step` once.
    self._step = 0
    self._positions[0] = self.start_position

  def action_spec(self, physics):
    return common.NO_ACTION

  def before_step(self, action, physics):
    common.CHECK_NO_ACTION(action)
    step = self._step
    self._commanded = self._commands[step]
    if 1 <= step <= self._segment.n_steps:  # else the servos keep their targets
      physics.set_arm_targets(self._follower.reach(step))

  def after_step(self, physics):
    step = self._step
    if step < self.total_steps:
      views = physics.views
      self._positions[step + 1] = views.end_effector_position
      self._joint_velocities[step] = views.arm_joint_velocities
    self._step = step + 1
    super().after_step(physics)

  def get_observation(self, physics):
    views = physics.views
    return {'joint_positions': views.arm_joint_positions.copy(),
            'joint_velocities': views.arm_joint_velocities.copy(),
            'end_effector_position': views.end_effector_position.copy(),
            'commanded_position': self._commanded.copy(),
            'end_position': self.end_position.copy()}

  def get_reward(self, physics):
    x, y, z = (physics.views.end_effector_position - self._commanded).tolist()
    return rewards.tracking((x * x + y * y + z * z) ** 0.5)

  def time_limit(self):
    """Returns a time limit (s) one control step past the planned end: a safety net,
    since the episode ends through `get_termination` after `total_steps`."""
    return (self.total_steps + 1) * common.CONTROL_TIMESTEP

  def get_termination(self, physics):
    if self._step >= self.total_steps:
      return 1.0
    return None

  def motion_summary(self):
    """Returns peak speed, peak acceleration, peak joint speed, worst tracking and final error
    of the steps so far.

    Speeds and accelerations are finite differences of the tool point sampled
    once per control step, as the chapter measures them; the tracking error is
    the tool point's distance from its command over the move phase.
    """
    steps = min(self._step, self.total_steps)
    positions = self._positions[:steps + 1]
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / common.CONTROL_TIMESTEP
    accelerations = np.abs(np.diff(speeds)) / common.CONTROL_TIMESTEP
    moving = min(steps, self.move_steps + 1)
    tracking = np.linalg.norm(positions[1:moving + 1] - self._commands[:moving], axis=1)
    return {
        'peak_speed': float(np.max(speeds, initial=0.0)),
        'peak_acceleration': float(np.max(accelerations, initial=0.0)),
        'peak_joint_speed': float(np.max(np.abs(self._joint_velocities[:steps]), initial=0.0)),
        'max_tracking_error': float(np.max(tracking, initial=0.0)),
        'final_error': float(np.linalg.norm(positions[-1] - self.end_position)),
    }
