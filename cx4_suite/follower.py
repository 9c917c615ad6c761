"""Turns the state machine's Cartesian commands into the arm's joint targets through IK."""

import numpy as np

from cx4_suite import ik

KNOT_SPACING = 0.01  # m between the IK knots of a motion (see IkFollower)


class IkFollower:
  """Turns the machine's commands into the arm's joint targets through DLS IK.

  Along a motion, IK is solved at knots no more than `knot_spacing` apart on the
  segment, one knot ahead, and the joint targets of the steps in between are
  interpolated linearly in the segment's fraction between the knots' solutions:
  the tool point then leaves the straight line by the chord error of the joint
  path, which benchmarks/run_benchmarks.py measures. Every knot lands exactly,
  the segment's end included. Each knot's solve starts from a prediction: with
  the tool axis kept, the joints extrapolated along the last knots; for
  position only, the last knot's solution moved by the last Jacobian's damped
  pseudo-inverse of the knot's displacement (extrapolating the joints would
  repeat the null-space pull). With `knot_spacing` None every step is solved,
  from the last solution plus its change.

  Attributes:
    joints: the current joint targets (rad).
    ik_failures: solves that did not converge.
    worst_ik_error: the largest remaining IK position error (m).
  """

  def __init__(self, solver, tool_axis, knot_spacing=KNOT_SPACING):
    """Args: solver, an `ik.DlsIkSolver` of the arm; tool_axis, the world tool direction
    every solve keeps (None: position only); knot_spacing, m between knots, or None."""
    self._tool_axis = tool_axis
    self._spacing = knot_spacing
    self._predict = tool_axis is not None
    self._tracker = ik.TrackingSolver(solver, predict=self._predict)
    self._solver = solver
    self.joints = np.zeros(solver.n_joints)
    self._behind = np.zeros(solver.n_joints)  # the joints at the knot behind
    self._span = np.zeros(solver.n_joints)  # the knot ahead's joints less the one behind's
    self._slope = np.zeros(solver.n_joints)  # of the joints in the fraction, between the last two
    self._guess = np.zeros(solver.n_joints)
    self._knot_step = np.zeros(solver.n_joints)  # the position-only prediction's joint change
    self._segment = None
    self._knot = 0
    self._fractions = (0.0, 0.0)  # of the knots behind and ahead
    self._previous_fraction = None  # of the knot before the one behind, once there is one
    self.ik_failures = 0
    self.worst_ik_error = 0.0

  def reset(self, joints):
    """Starts an episode at `joints` (rad), as if none had run before."""
    self._tracker.reset(joints)
    self._solver.forget()
    np.copyto(self.joints, joints)
    self._segment = None
    self.ik_failures = 0
    self.worst_ik_error = 0.0

  def follow(self, command):
    """Returns the joint targets (rad, a view kept up to date) for `command`."""
    if command.new_segment:
      self._tracker.settle()
      self._segment = None
    if command.solve:
      if self._spacing is None or command.segment is None:
        result = self._tracker.solve(command.position, self._tool_axis, command.finger_axis)
        self._count(result)
        np.copyto(self.joints, result.joint_positions)
      else:
        self._interpolate(command)
    return self.joints

  def _count(self, result):
    if not result.converged:
      self.ik_failures += 1
    if result.position_error > self.worst_ik_error:
      self.worst_ik_error = result.position_error

  def _interpolate(self, command):
    """Sets `joints` for the command's step of its segment, solving the next knot if due."""
    segment, step = command.segment, command.step
    if segment is not self._segment:
      self._segment, self._knot = segment, 0
      self._fractions = (0.0, 0.0)
      self._previous_fraction = None
      np.copyto(self._behind, self.joints)  # the segment starts from the current targets
      self._span[:] = 0.0
    if step > self._knot:
      self._next_knot(segment, step, command.finger_axis)
    behind, ahead = self._fractions
    weight = 1.0 if ahead == behind else (segment.fraction(step) - behind) / (ahead - behind)
    np.multiply(self._span, weight, out=self.joints)
    self.joints += self._behind

  def _next_knot(self, segment, step, finger_axis):
    """Solves the knot after `step`: it becomes the one ahead, the last one the one behind.

    With the tool axis kept, the solve starts from the joints extrapolated along
    the last knots: a quadratic in the fraction through the last three (a line
    through two); for position only, from the first-order step of the last Jacobian.
    """
    first, behind = self._fractions
    if self._knot:
      self._behind += self._span
    self._knot, ahead = segment.knot_after(step, behind, self._spacing)
    np.copyto(self._guess, self._behind)
    if not self._predict:
      self._solver.position_step((ahead - behind) * segment.delta, self._knot_step)
      self._guess += self._knot_step
    elif self._predict and behind > first:
      slope = self._span / (behind - first)
      self._guess += slope * (ahead - behind)
      if self._previous_fraction is not None:
        curvature = (slope - self._slope) / (behind - self._previous_fraction)
        self._guess += curvature * ((ahead - behind) * (ahead - first))
      np.copyto(self._slope, slope)
      self._previous_fraction = first
    position = segment.start + ahead * segment.delta
    result = self._solver.solve(self._guess, position, self._tool_axis, finger_axis)
    self._count(result)
    np.subtract(result.joint_positions, self._behind, out=self._span)
    self._fractions = (behind, ahead)
