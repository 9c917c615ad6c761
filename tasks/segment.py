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
from dm_env import specs

from cx4_suite import ik
from cx4_suite.tasks import base
from cx4_suite.tasks import common

TRACKING_TOLERANCE = 0.002  # m, tool point to commanded point for full reward
TRACKING_MARGIN = 0.05  # m, over which the reward falls off
MOVING, HOLDING = 'MOVE', 'HOLD'


class SegmentTask(base.Task):
  """Move the tool point from its start to `start + offset` along a timed segment."""

  def __init__(self, start_pose, offset, fraction, move_steps, hold_steps,
               ik_iterations, random=None):
    """Args:
      start_pose: the six arm joint angles at rest at the start (rad).
      offset: the segment's vector from the start tool position (m).
      fraction: function of the control step index (0-based) -> progress in [0, 1].
      move_steps: control steps the motion is planned to take.
      hold_steps: control steps after the motion, commanding the end point.
      ik_iterations: the IK's iteration limit per control step.
      random: seed or `numpy.random.RandomState`.
    """
    super().__init__(random=random)
    self._start_pose = np.asarray(start_pose, dtype=float)
    self._offset = np.asarray(offset, dtype=float)
    self._fraction = fraction
    self.move_steps = move_steps
    self.total_steps = move_steps + hold_steps
    self._ik_iterations = ik_iterations
    self._ik = None
    self.start_position = np.zeros(3)  # m, set when an episode starts
    self.end_position = np.zeros(3)
    self.commanded_position = np.zeros(3)
    self._step = 0
    self._positions = []
    self._joint_speeds = []
    self._tracking_errors = []

  @property
  def state(self):
    """'MOVE' while the commanded point travels, 'HOLD' after."""
    return MOVING if self._step <= self.move_steps else HOLDING

  def initialize_episode(self, physics):
    if self._ik is None:
      self._ik = ik.TrackingSolver(ik.arm_solver(physics, max_iterations=self._ik_iterations),
                                   predict=False)
    common.start_arm(physics, self._start_pose, 0.0)
    physics.forward()
    self.start_position = physics.end_effector_position()
    self.end_position = self.start_position + self._offset
    self.commanded_position = self.start_position.copy()
    self._ik.reset(self._start_pose)
    super().initialize_episode(physics)
    # After the base class, whose colour update runs `after_step` once.
    self._step = 0
    self._positions = [self.start_position]
    self._joint_speeds = []
    self._tracking_errors = []

  def action_spec(self, physics):
    return specs.BoundedArray((0,), float, np.zeros(0), np.zeros(0), name='none')

  def before_step(self, action, physics):
    progress = self._fraction(self._step)
    self.commanded_position = self.start_position + progress * self._offset
    physics.set_arm_targets(self._ik.solve(self.commanded_position).joint_positions)

  def after_step(self, physics):
    position = physics.end_effector_position()
    self._positions.append(position)
    self._joint_speeds.append(float(np.max(np.abs(physics.arm_joint_velocities()))))
    if self._step <= self.move_steps:
      self._tracking_errors.append(float(np.linalg.norm(position - self.commanded_position)))
    self._step += 1
    super().after_step(physics)

  def get_observation(self, physics):
    obs = collections.OrderedDict()
    obs['joint_positions'] = physics.arm_joint_positions().copy()
    obs['joint_velocities'] = physics.arm_joint_velocities().copy()
    obs['end_effector_position'] = physics.end_effector_position()
    obs['commanded_position'] = self.commanded_position.copy()
    obs['end_position'] = self.end_position.copy()
    return obs

  def get_reward(self, physics):
    error = float(np.linalg.norm(physics.end_effector_position() - self.commanded_position))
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
