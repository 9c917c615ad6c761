"""Turns the state machine's Cartesian commands into the arm's joint targets through IK."""

import numpy as np

from cx4_suite import ik

KNOT_SPACING = 0.01  # m between the IK knots of a motion (see IkFollower)


class IkFollower:
  """Turns the machine's commands into the arm's joint targets through DLS IK.

  A motion's joint targets are known when it starts: its segment fixes every
  step's command, and each solve starts from the solutions before it, not from
  the measured joints. So the first command of a segment solves the whole
  segment at once (`follow_segment`) into a table of joint targets, one row a
  control step, and every command of it after reads its row.

  Along a motion, IK is solved at knots no more than `knot_spacing` apart on the
  segment, and the joint targets of the steps in between are interpolated
  linearly in the segment's fraction between the knots' solutions: the tool
  point then leaves the straight line by the chord error of the joint path,
  which benchmarks/run_benchmarks.py measures. Every knot lands exactly, the
  segment's end included. Each knot's solve starts from a prediction: with the
  tool axis kept, the joints extrapolated along the last knots; for position
  only, the last knot's solution moved by the last Jacobian's damped
  pseudo-inverse of the knot's displacement (extrapolating the joints would
  repeat the null-space pull). With `knot_spacing` None every step is solved,
  from the last solution plus its change.

  Attributes:
    joints: the current joint targets (rad; read-only).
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
    self._segment = None
    self._rows = None  # the current segment's joint targets, a row (a view) for each step
    self._failures = None  # of its solves that did not converge, up to each step
    self._worst = None  # of its solves' remaining position errors (m), up to each step
    self._reached = 0  # the last step of it commanded
    self._committed = (0, 0.0)  # (failures, worst error) of the segments before it

  def reset(self, joints):
    """Starts an episode at `joints` (rad), as if none had run before."""
    self._tracker.reset(joints)
    self._solver.forget()
    self.joints = np.array(joints, dtype=float)
    self._segment = None
    self._committed = (0, 0.0)

  @property
  def ik_failures(self):
    """The solves so far that did not converge."""
    failures = self._committed[0]
    return failures if self._segment is None else failures + self._failures[self._reached]

  @property
  def worst_ik_error(self):
    """The largest remaining IK position error (m) of the solves so far."""
    worst = self._committed[1]
    if self._segment is not None and self._worst[self._reached] > worst:
      return self._worst[self._reached]
    return worst

  def follow(self, command):
    """Returns the joint targets (rad, read-only) for `command`."""
    if command.solve:
      if command.segment is not self._segment:
        self.follow_segment(command.segment, command.finger_axis)
      return self.reach(command.step)
    return self.joints

  def reach(self, step):
    """Returns the joint targets (rad, read-only) of step `step` of the segment last solved
    (`follow_segment`), which become the current ones."""
    self._reached = step
    self.joints = self._rows[step]
    return self.joints

  def follow_segment(self, segment, finger_axis):
    """Solves `segment` from the current joint targets, with the fingers along `finger_axis`
    (None: any), and returns its joint targets: a read-only (n_steps + 1, joints) table whose
    row k is step k's (row 0 the targets it starts from). Its solves count towards
    `ik_failures` and `worst_ik_error` as far as `follow` has reached along it."""
    self._committed = (self.ik_failures, self.worst_ik_error)
    table = np.empty((segment.n_steps + 1, self._solver.n_joints))
    table[0] = self.joints
    failures = np.zeros(segment.n_steps + 1, dtype=int)
    errors = np.zeros(segment.n_steps + 1)
    if self._spacing is None:
      self._solve_every_step(segment, finger_axis, table, failures, errors)
    else:
      _Knots(self, segment, finger_axis).fill(table, failures, errors)
    table.setflags(write=False)
    self._segment, self._rows, self._reached = segment, list(table), 0
    self._failures = np.cumsum(failures).tolist()
    self._worst = np.maximum.accumulate(errors).tolist()
    return table

  def _solve_every_step(self, segment, finger_axis, table, failures, errors):
    """Fills `table` with a solve every step, each from the last solution plus its change."""
    self._tracker.settle()
    for step, position in enumerate(segment.positions()[1:], start=1):
      result = self._tracker.solve(position, self._tool_axis, finger_axis)
      failures[step] = not result.converged
      errors[step] = result.position_error
      table[step] = result.joint_positions


class _Knots:
  """The knots of one segment, solved in order, and the joint targets interpolated between.

  Knot i's joints are `behinds[i]` and the next knot's less them `spans[i]`, a row each
  (a segment has at most one knot a step). Each knot is solved at the step after the
  one before it: its failures and errors count from there.
  """

  def __init__(self, follower, segment, finger_axis):
    n = follower._solver.n_joints  # pylint: disable=protected-access
    self._follower = follower
    self._segment = segment
    self._finger_axis = finger_axis
    self._behinds = np.empty((segment.n_steps, n))
    self._behinds[0] = follower.joints  # the segment starts from the current targets
    self._spans = np.zeros((segment.n_steps, n))
    self._count = 0  # knots solved
    self._slope = np.zeros(n)  # of the joints in the fraction, between the last two
    self._guess = np.zeros(n)
    self._knot_step = np.zeros(n)  # the position-only prediction's joint change
    self._knot = 0
    self._fractions = (0.0, 0.0)  # of the knots behind and ahead
    self._previous_fraction = None  # of the knot before the one behind, once there is one

  def fill(self, table, failures, errors):
    """Writes every step's joint targets into `table`, each knot's solve into `failures` and
    `errors` at the step it is solved in.

    The knots are solved in order; then every step's targets are interpolated at once,
    between the knots behind and ahead of it, linearly in the segment's fraction.
    """
    segment = self._segment
    n = segment.n_steps
    firsts, behinds, aheads = [], [], []
    step = 1
    while step <= n:
      result = self._next_knot(step)
      failures[step] = not result.converged
      errors[step] = result.position_error
      behind, ahead = self._fractions
      firsts.append(step)
      behinds.append(behind)
      aheads.append(ahead)
      step = self._knot + 1
    # Each step's knot interval, and its weight there (1 where the interval has no length).
    interval = np.repeat(np.arange(len(firsts)), np.diff(firsts + [n + 1]))
    behind, ahead = np.array(behinds)[interval], np.array(aheads)[interval]
    length = ahead - behind
    flat = length == 0.0
    length[flat] = 1.0
    weights = (np.array(segment.fractions()[1:]) - behind) / length
    weights[flat] = 1.0
    np.multiply(self._spans[interval], weights[:, np.newaxis], out=table[1:])
    table[1:] += self._behinds[interval]

  def _next_knot(self, step):
    """Solves the knot after `step`: it becomes the one ahead, the last one the one behind;
    returns its `IkResult`.

    With the tool axis kept, the solve starts from the joints extrapolated along
    the last knots: a quadratic in the fraction through the last three (a line
    through two); for position only, from the first-order step of the last Jacobian.
    """
    follower, segment = self._follower, self._segment
    solver = follower._solver  # pylint: disable=protected-access
    first, behind = self._fractions
    index = self._count
    joints = self._behinds[index]
    if index:
      span = self._spans[index - 1]
      np.add(self._behinds[index - 1], span, out=joints)
    self._knot, ahead = segment.knot_after(step, behind, follower._spacing)  # pylint: disable=protected-access
    np.copyto(self._guess, joints)
    if not follower._predict:  # pylint: disable=protected-access
      solver.position_step((ahead - behind) * segment.delta, self._knot_step)
      self._guess += self._knot_step
    elif behind > first:
      slope = span / (behind - first)
      self._guess += slope * (ahead - behind)
      if self._previous_fraction is not None:
        curvature = (slope - self._slope) / (behind - self._previous_fraction)
        self._guess += curvature * ((ahead - behind) * (ahead - first))
      np.copyto(self._slope, slope)
      self._previous_fraction = first
    position = segment.positions()[self._knot]  # start + ahead * delta
    result = solver.solve(self._guess, position, follower._tool_axis, self._finger_axis)  # pylint: disable=protected-access
    np.subtract(result.joint_positions, joints, out=self._spans[index])
    self._fractions = (behind, ahead)
    self._count = index + 1
    return result
