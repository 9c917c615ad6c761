"""The IK follower: commands of the state machine turned into joint targets, on the machine's
kinematic stand-in for the physics and a linear stand-in for the IK, and with the arm's own
IK: the axes it holds and where each solve starts."""

import math
import types

import numpy as np
import pytest

from cx4_suite import follower
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import motion
from cx4_suite import physics as physics_lib
from cx4_suite import trajectory

import conftest  # pylint: disable=wrong-import-order
from kinematic import DT, START  # pylint: disable=wrong-import-order
from kinematic import new_machine as _machine  # the machine on its kinematic stand-in


class LinearSolver:
  """A stand-in IK whose solution is the target's coordinates: joints = (x, y, z, 0, 0, 0)."""
  n_joints = 6

  def __init__(self):
    self.calls = 0
    self.targets = []

  def forget(self):
    """Nothing to forget: the stand-in keeps no Jacobian."""

  def solve(self, initial, target, axis=None, finger=None):
    del initial, axis, finger
    self.calls += 1
    self.targets.append(np.array(target))
    joints = np.concatenate([target, np.zeros(3)])
    return ik.IkResult(joints, self.calls % 2 == 0, 1e-3 * self.calls, 0.0, 1)


@pytest.mark.parametrize('spacing', [None, 0.005, 0.01, 0.05])
def test_the_ik_follower_lands_every_step_on_the_line_and_holds_between_motions(spacing):
  solver = LinearSolver()
  ik_follower = follower.IkFollower(solver, (0.0, 0.0, -1.0), knot_spacing=spacing)
  machine, physics = _machine()
  ik_follower.reset(np.concatenate([START, np.zeros(3)]))
  held, solving_steps, segments = None, 0, {}
  while not machine.done:
    command = machine.step(physics)
    physics.apply(command)
    joints = ik_follower.follow(command).copy()
    if command.solve:
      # Interpolated or solved, the joints map onto the commanded point: the solver is linear.
      np.testing.assert_allclose(joints[:3], command.position, atol=1e-12)
      held = joints
      solving_steps += 1
      # The segment is kept with its id, so that a later one cannot reuse the id.
      segments[id(command.segment)] = (command.segment, command.segment.profile.distance)
    elif held is not None:
      np.testing.assert_array_equal(joints, held)  # dwells and grips keep the last targets
  if spacing is None:
    assert solver.calls == solving_steps
  else:
    # Each knot lies as far as it can within the spacing: more than half of it on, as a
    # control step travels at most 1.4 mm (0.07 m/s).
    assert solver.calls <= sum(math.ceil(2 * length / spacing) + 1
                               for _, length in segments.values())
    assert solver.calls < solving_steps / 2
  assert ik_follower.ik_failures == (solver.calls + 1) // 2
  assert ik_follower.worst_ik_error == pytest.approx(1e-3 * solver.calls)


@pytest.mark.parametrize('profile', ['trapezoid', 'scurve', 'step'])
def test_a_segments_positions_are_its_steps_positions_bit_for_bit(profile):
  segment = motion.Segment([0.1, 0.2, 0.3], [0.05, -0.02, 0.1], profile, (0.07, 0.9, 5.0), 0.02)
  positions = segment.positions(segment.n_steps + 5)  # and some steps past its end
  assert not positions.flags.writeable
  for step, row in enumerate(positions):
    np.testing.assert_array_equal(row, segment.position(step))
  knot, fraction = segment.knot_after(1, segment.fraction(1), 0.01)
  assert 1 <= knot <= segment.n_steps and fraction == segment.fraction(knot)
  assert segment.fraction(knot) - segment.fraction(1) <= 0.01 / segment.profile.distance
  assert (knot == segment.n_steps
          or segment.fraction(knot + 1) - segment.fraction(1) > 0.01 / segment.profile.distance)


def test_failures_count_only_as_far_as_the_commands_reached():
  solver = LinearSolver()
  ik_follower = follower.IkFollower(solver, (0.0, 0.0, -1.0), knot_spacing=0.01)
  ik_follower.reset(np.zeros(6))
  segment = motion.Segment(np.zeros(3), [0.1, 0.0, 0.0], 'trapezoid', (0.07, 0.9, 5.0), DT)
  table = ik_follower.follow_segment(segment, None)
  assert table.shape == (segment.n_steps + 1, 6) and not table.flags.writeable
  assert solver.calls >= 10  # every knot of the 10 cm solved at once, every 1 cm at most
  assert ik_follower.ik_failures == 0 and ik_follower.worst_ik_error == 0.0  # none reached
  ik_follower.reach(1)  # the first knot is solved at step 1: the stand-in's call 1 fails
  assert ik_follower.ik_failures == 1 and ik_follower.worst_ik_error == pytest.approx(1e-3)
  ik_follower.reach(segment.n_steps)
  assert ik_follower.ik_failures == (solver.calls + 1) // 2
  assert ik_follower.worst_ik_error == pytest.approx(1e-3 * solver.calls)
  np.testing.assert_array_equal(ik_follower.joints, table[-1])
  # Each knot is solved at the step after the knot before it, and counts from there: the
  # stand-in's odd calls fail.
  positions = segment.positions().tolist()
  knots = [positions.index(target.tolist()) for target in solver.targets]
  assert knots[-1] == segment.n_steps and len(set(knots)) == len(knots)
  for call, solved_at in enumerate([1] + [knot + 1 for knot in knots[:-1]], start=1):
    ik_follower.reach(solved_at)
    assert ik_follower.ik_failures == (call + 1) // 2, call
    ik_follower.reach(solved_at - 1)
    assert ik_follower.ik_failures == call // 2, call


# ---- with the arm's own IK ----------------------------------------------------------------

_ARM = physics_lib.build_physics()
# A 54 cm top-down move across the workspace, from 12 cm above the floor to 4 cm.
_FROM = model.workspace_point(0.33, -0.3, 0.12)
_TO = model.workspace_point(0.35, 0.4, 0.04)
_FINGERS = (0.6, 0.8, 0.0)  # a finger axis 127 degrees from the start pose's (-1, 0, 0)


class RecordingSolver:
  """The arm's solver, keeping each solve's start, target and result."""

  def __init__(self, solver):
    self._solver = solver
    self.n_joints = solver.n_joints
    self.solves = []  # (start joints, target, result)

  def forget(self):
    self._solver.forget()

  def position_step(self, displacement, out):
    self._solver.position_step(displacement, out)

  def solve(self, initial, target, axis=None, finger=None):
    result = self._solver.solve(initial, target, axis, finger)
    self.solves.append((np.array(initial), np.array(target), result))
    return result


def _start_joints():
  return ik.arm_solver(_ARM).solve(conftest.HOME_POSE, _FROM,
                                   model.TOP_DOWN_AXIS).joint_positions


def _followed(tool_axis, finger_axis=None, spacing=follower.KNOT_SPACING, duration=None):
  """Returns (follower, recording solver, segment, table) of the move solved by the arm's IK."""
  solver = RecordingSolver(ik.arm_solver(_ARM))
  ik_follower = follower.IkFollower(solver, tool_axis, knot_spacing=spacing)
  ik_follower.reset(_start_joints())
  segment = motion.Segment(_FROM, _TO - _FROM, 'trapezoid', (0.07, 0.9, 5.0), 0.02, duration)
  return ik_follower, solver, segment, ik_follower.follow_segment(segment, finger_axis)


def _pose(joints):
  """Returns (tool point, tool axis, finger axis) of the arm at `joints`."""
  _ARM.data.qpos[:6] = joints
  _ARM.forward()
  return _ARM.end_effector_position(), _ARM.tool_axis(), _ARM.finger_axis()


def test_a_fresh_follower_has_no_failures_no_error_and_zero_targets():
  ik_follower = follower.IkFollower(LinearSolver(), model.TOP_DOWN_AXIS)
  assert ik_follower.ik_failures == 0 and ik_follower.worst_ik_error == 0.0
  np.testing.assert_array_equal(ik_follower.joints, np.zeros(6))


@pytest.mark.parametrize('spacing', [follower.KNOT_SPACING, None])
def test_every_step_keeps_the_tool_axis_and_turns_the_fingers_to_their_axis(spacing):
  ik_follower, _, segment, table = _followed(model.TOP_DOWN_AXIS, _FINGERS, spacing)
  start = _start_joints()
  np.testing.assert_array_equal(table[0], start)  # row 0: the targets it starts from
  assert _pose(start)[2][0] < -0.99  # the fingers start along -x
  for step in range(1, segment.n_steps + 1):  # each within the IK's tolerance (0.23 unheld)
    _, tool_axis, _ = _pose(table[step])
    assert np.linalg.norm(np.cross(tool_axis, model.TOP_DOWN_AXIS)) < ik.AXIS_TOLERANCE, step
  # The knots' solves, and so the segment's end, hold both axes to the IK's tolerance.
  point, tool_axis, finger_axis = _pose(table[-1])
  assert np.linalg.norm(point - _TO) < ik.POSITION_TOLERANCE
  assert np.linalg.norm(np.cross(tool_axis, model.TOP_DOWN_AXIS)) < ik.AXIS_TOLERANCE
  assert np.linalg.norm(np.cross(finger_axis, _FINGERS)) < ik.AXIS_TOLERANCE
  ik_follower.reach(segment.n_steps)
  assert ik_follower.ik_failures == 0 and type(ik_follower.ik_failures) is int  # pylint: disable=unidiomatic-typecheck
  assert ik_follower.worst_ik_error < ik.POSITION_TOLERANCE


def test_without_a_tool_axis_the_tool_tilts_as_position_only_ik_leaves_it():
  _, _, _, table = _followed(None)
  point, tool_axis, _ = _pose(table[-1])
  assert np.linalg.norm(point - _TO) < ik.POSITION_TOLERANCE
  assert tool_axis[2] > -0.99  # 0.969 down: nothing held it vertical


def _knots(solver, segment, start):
  """Returns [(fraction, solution)] of the segment's start and each knot, in order."""
  delta = segment.delta
  points = [(0.0, start)]
  for _, target, result in solver.solves:
    points.append((float(np.dot(target - segment.start, delta) / np.dot(delta, delta)),
                   result.joint_positions))
  return points


def test_each_knot_starts_from_the_quadratic_through_the_last_three():
  _, solver, segment, _ = _followed(model.TOP_DOWN_AXIS)
  points = _knots(solver, segment, _start_joints())
  assert len(solver.solves) >= 20
  np.testing.assert_array_equal(solver.solves[0][0], points[0][1])  # the first: where it stands
  (f0, y0), (f1, y1) = points[0], points[1]
  line = y1 + (y1 - y0) / (f1 - f0) * (points[2][0] - f1)
  np.testing.assert_allclose(solver.solves[1][0], line, rtol=0, atol=1e-12)  # the second: a line
  for k in range(3, len(points)):
    (fa, ya), (fb, yb), (fc, yc) = points[k - 3:k]
    f = points[k][0]
    quadratic = (ya * (f - fb) * (f - fc) / ((fa - fb) * (fa - fc))
                 + yb * (f - fa) * (f - fc) / ((fb - fa) * (fb - fc))
                 + yc * (f - fa) * (f - fb) / ((fc - fa) * (fc - fb)))
    np.testing.assert_allclose(solver.solves[k - 1][0], quadratic, rtol=0, atol=1e-9)
  # Started so close, every knot after the first converges in at most two iterations.
  assert all(result.iterations <= 2 for _, _, result in solver.solves[1:])


def _guess_errors(solver, start):
  """Returns, for each solve after the first, how far its start lay from its solution over
  how far the solution lies from the one before."""
  errors, before = [], start
  for initial, _, result in solver.solves:
    after = result.joint_positions
    errors.append(np.linalg.norm(initial - after) / np.linalg.norm(after - before))
    before = after
  return errors[1:]


def test_position_only_knots_start_from_the_last_jacobians_step():
  _, solver, _, _ = _followed(None)
  errors = _guess_errors(solver, _start_joints())
  # The first-order step leaves a fifth of the way or less (0.09 to 0.19 here); from the last
  # solution alone it would be all of it.
  assert max(errors) < 0.3


def test_every_step_solving_predicts_with_the_tool_axis_and_not_without():
  _, held, _, _ = _followed(model.TOP_DOWN_AXIS, spacing=None)
  # From the last solution plus its change: a small part of each step is left (median 0.05).
  assert np.median(_guess_errors(held, _start_joints())) < 0.3
  _, free, _, _ = _followed(None, spacing=None)
  for (initial, _, _), (_, _, before) in zip(free.solves[1:], free.solves):
    np.testing.assert_array_equal(initial, before.joint_positions)  # from the last solution


class DelayedStep:
  """A profile of one's own (`trajectory.PROFILES` takes them): still for `delay` s, then a
  jump to the end."""
  name = 'delayed_step'
  peak_velocity = peak_acceleration = peak_jerk = math.inf

  def __init__(self, distance, v_max, a_max, j_max, duration=None):
    del v_max, a_max, j_max
    self.distance, self.duration, self.delay = distance, duration, 0.5 * duration

  def sample(self, t):
    times = np.asarray(t, dtype=float)
    fraction = np.where(times > self.delay, 1.0, 0.0)
    return fraction, np.zeros(times.shape), np.zeros(times.shape)


def test_knots_that_do_not_move_hold_their_solution(monkeypatch):
  # Still for 5 steps, then at the end for 5: two knot intervals of no length.
  monkeypatch.setitem(trajectory.PROFILES, 'delayed_step', DelayedStep)
  solver = RecordingSolver(ik.arm_solver(_ARM))
  ik_follower = follower.IkFollower(solver, model.TOP_DOWN_AXIS)
  ik_follower.reset(conftest.HOME_POSE)  # away from the segment's start: its first knot moves
  segment = motion.Segment(_FROM, _TO - _FROM, 'delayed_step', (0.07, 0.9, 5.0), 0.02, 0.2)
  table = ik_follower.follow_segment(segment, None)
  assert segment.fractions() == [0.0] * 6 + [1.0] * 5
  assert np.isfinite(table).all()
  first, last = (result.joint_positions for _, _, result in solver.solves[::len(solver.solves) - 1])
  assert np.abs(first - conftest.HOME_POSE).max() > 0.1
  for step in range(1, 6):  # the knot at the start, solved (to the interpolation's rounding)
    np.testing.assert_allclose(table[step], first, rtol=0, atol=1e-15)
  for step in range(6, 11):  # the knot at the end
    np.testing.assert_allclose(table[step], last, rtol=0, atol=1e-15)


def test_a_command_that_starts_a_segment_solves_it_with_the_commands_finger_axis():
  solver = RecordingSolver(ik.arm_solver(_ARM))
  ik_follower = follower.IkFollower(solver, model.TOP_DOWN_AXIS)
  ik_follower.reset(_start_joints())
  segment = motion.Segment(_FROM, _TO - _FROM, 'trapezoid', (0.07, 0.9, 5.0), 0.02)
  command = types.SimpleNamespace(solve=True, segment=segment, finger_axis=_FINGERS,
                                  step=segment.n_steps)
  _, _, finger_axis = _pose(ik_follower.follow(command))
  assert np.linalg.norm(np.cross(finger_axis, _FINGERS)) < ik.AXIS_TOLERANCE
