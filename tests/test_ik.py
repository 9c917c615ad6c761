"""Damped-least-squares IK: reaches what is reachable, reports what is not, touches nothing."""

import math
import tracemalloc

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cx4_suite import errors
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import physics as physics_lib
import conftest  # pylint: disable=wrong-import-order

DOWN = model.TOP_DOWN_AXIS


@pytest.fixture
def solver(base_physics):
  return ik.arm_solver(base_physics)


def _tool_point(physics, joints):
  physics.data.qpos[:6] = joints
  physics.forward()
  return physics.end_effector_position(), physics.tool_axis()


def test_position_only_solution_puts_the_tool_point_on_target(base_physics, solver):
  target = np.array([0.2, 0.1, 0.15])
  result = solver.solve(conftest.HOME_POSE, target)
  assert result.converged and result.axis_error == 0.0
  position, _ = _tool_point(base_physics, result.joint_positions)
  assert np.linalg.norm(position - target) < ik.POSITION_TOLERANCE


def test_top_down_solution_points_the_tool_down(base_physics, solver):
  target = np.array([0.18, 0.30, 0.0225])
  result = solver.solve(conftest.HOME_POSE, target, DOWN)
  assert result.converged
  position, axis = _tool_point(base_physics, result.joint_positions)
  assert np.linalg.norm(position - target) < ik.POSITION_TOLERANCE
  assert np.linalg.norm(np.cross(axis, DOWN)) < ik.AXIS_TOLERANCE
  assert axis[2] < -0.99


_PHYSICS = physics_lib.build_physics()
_SOLVER = ik.arm_solver(_PHYSICS)
# Points of the documented workspace, 2 to 16 cm above the floor.
WORKSPACE_TARGETS = st.builds(model.workspace_point, st.floats(*model.WORKSPACE_RADIUS),
                              st.floats(-model.WORKSPACE_ANGLE, model.WORKSPACE_ANGLE),
                              st.floats(0.02, 0.16))


@settings(max_examples=60, deadline=None)
@given(target=WORKSPACE_TARGETS)
def test_documented_workspace_is_reachable_top_down(target):
  result = _SOLVER.solve(conftest.HOME_POSE, target, DOWN)
  assert result.converged, result
  lower, upper = _PHYSICS.arm_joint_range.T
  assert np.all(result.joint_positions >= lower) and np.all(result.joint_positions <= upper)


def test_unreachable_target_is_reported_not_accepted(solver):
  result = solver.solve(conftest.HOME_POSE, [1.5, 1.5, 0.1], DOWN)
  assert not result.converged
  assert result.position_error > 0.5
  assert result.iterations == ik.MAX_ITERATIONS


def test_solution_respects_joint_limits(base_physics, solver):
  result = solver.solve(conftest.HOME_POSE, [0.48, 0.15, 1.2])  # straight above the base
  lower, upper = base_physics.arm_joint_range.T
  assert np.all(result.joint_positions >= lower) and np.all(result.joint_positions <= upper)
  assert not result.converged


def test_nan_target_stops_without_nan(solver):
  result = solver.solve(conftest.HOME_POSE, [np.nan, 0.0, 0.1])
  assert not result.converged
  assert np.all(np.isfinite(result.joint_positions))


def test_simulation_data_is_never_touched(base_physics, solver):
  before = base_physics.data.qpos.copy(), base_physics.data.site_xpos.copy()
  solver.solve(conftest.HOME_POSE, [0.2, 0.2, 0.1], DOWN)
  np.testing.assert_array_equal(base_physics.data.qpos, before[0])
  np.testing.assert_array_equal(base_physics.data.site_xpos, before[1])


def test_warm_start_converges_in_a_few_iterations(solver):
  first = solver.solve(conftest.HOME_POSE, [0.2, 0.2, 0.06], DOWN)
  nearby = solver.solve(first.joint_positions, [0.2014, 0.2, 0.06], DOWN)
  assert nearby.converged and nearby.iterations <= 5
  assert first.iterations > nearby.iterations


def test_memory_per_solve_does_not_grow_with_iterations(solver):
  def peak(target):
    solver.solve(conftest.HOME_POSE, target, DOWN)  # warm up any lazy allocation
    tracemalloc.start()
    solver.solve(conftest.HOME_POSE, target, DOWN)
    size = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return size
  few = peak([0.2, 0.2, 0.06])
  many = peak([1.5, 1.5, 0.1])  # 300 iterations
  assert many <= few + 512


def test_finger_axis_fixes_the_gripper_yaw(base_physics, solver):
  finger = np.array([np.cos(0.5), np.sin(0.5), 0.0])
  result = solver.solve(conftest.HOME_POSE, [0.2, 0.25, 0.05], DOWN, finger)
  assert result.converged
  base_physics.data.qpos[:6] = result.joint_positions
  base_physics.forward()
  assert np.dot(base_physics.finger_axis(), finger) > 1 - 1e-4
  assert np.dot(base_physics.tool_axis(), DOWN) > 1 - 1e-4


def test_a_position_step_uses_the_last_position_only_jacobian(base_physics, solver):
  home = conftest.HOME_POSE
  start, _ = _tool_point(base_physics, home)
  solved = solver.solve(home, start + [0.0, 0.0, 0.01]).joint_positions
  displacement = np.array([0.0, 0.005, 0.0])
  first = np.zeros(6)
  solver.position_step(displacement, first)
  # A solve with the tool axis elsewhere does not change the position-only prediction.
  solver.solve(home, start + [0.03, -0.04, 0.02], DOWN)
  second = np.zeros(6)
  solver.position_step(displacement, second)
  np.testing.assert_array_equal(second, first)
  # The prediction moves the tool point by the displacement, to first order.
  moved, _ = _tool_point(base_physics, solved + first)
  np.testing.assert_allclose(moved - (start + [0.0, 0.0, 0.01]), displacement, atol=3e-4)


@pytest.mark.parametrize('ratio', [0.0, 1.0, -0.5, 'high', float('nan')])
def test_a_stall_ratio_outside_0_to_1_is_refused(base_physics, ratio):
  with pytest.raises(errors.InvalidParameterError, match='^stall_ratio must be'):
    ik.arm_solver(base_physics, stall_ratio=ratio)


@settings(max_examples=30, deadline=None)
@given(target=WORKSPACE_TARGETS)
def test_a_stall_ratio_leaves_a_reachable_solve_as_it_was(target):
  full = _SOLVER.solve(conftest.HOME_POSE, target, DOWN)
  stalling = ik.arm_solver(_PHYSICS, stall_ratio=0.99).solve(conftest.HOME_POSE, target, DOWN)
  assert full.converged and stalling.converged
  np.testing.assert_array_equal(stalling.joint_positions, full.joint_positions)


def test_warm_stalling_solves_stay_as_near_an_unreachable_target_as_a_full_one(base_physics):
  # At the floor, 5 cm from the base axis: out of reach with the tool pointing down, but
  # near, as ee_delta's references are (within 5 cm of the tool point).
  target = [0.05, 0.02, 0.0]
  full = ik.arm_solver(base_physics).solve(conftest.HOME_POSE, target, DOWN)
  stalling = ik.arm_solver(base_physics, stall_ratio=0.99)
  joints, iterations = conftest.HOME_POSE, 0
  for _ in range(10):  # a tracker's solves, each from the last one's joints
    result = stalling.solve(joints, target, DOWN)
    joints, iterations = result.joint_positions, iterations + result.iterations
    assert not result.converged
  assert not full.converged and full.iterations == ik.MAX_ITERATIONS
  assert iterations < ik.MAX_ITERATIONS / 5
  assert result.position_error < full.position_error + 0.01


# The solvers' options: each refused outside its range, by name, and taken at its bounds.

_BAD_OPTIONS = [
    ('arm', 'damping', 0.0, 1e-3), ('arm', 'position_tolerance', 0.0, 1e-9),
    ('arm', 'axis_tolerance', -1e-3, 1e-9), ('arm', 'step_size', 0.0, 1.0),
    ('arm', 'step_size', 1.0 + 1e-9, 1e-9), ('arm', 'max_iterations', 0, 1),
    ('differential', 'max_damping', 0.0, 10.0), ('differential', 'factor', 1.0, 1.0 + 1e-9),
    ('differential', 'shrink_ratio', 0.0, 1e-9), ('differential', 'shrink_ratio', 1.0 + 1e-9, 0.8),
    ('differential', 'grow_ratio', 1.0 + 1e-9, 1.0),
]


def _solver(kind, **options):
  make = ik.arm_solver if kind == 'arm' else ik.differential_arm_solver
  return make(_PHYSICS, **options)


@pytest.mark.parametrize('kind, name, bad, good', _BAD_OPTIONS)
def test_a_solver_option_out_of_its_range_is_refused_by_name(kind, name, bad, good):
  with pytest.raises(errors.InvalidParameterError, match=f'^{name} must be'):
    _solver(kind, **{name: bad})
  _solver(kind, **{name: good})  # the bound, or just inside it


def test_a_differential_solvers_damping_range_and_ratios_must_be_in_order():
  with pytest.raises(errors.InvalidParameterError, match=r'^max_damping must be at least'):
    _solver('differential', damping=0.2, max_damping=0.1)
  with pytest.raises(errors.InvalidParameterError, match='^grow_ratio must be'):
    _solver('differential', shrink_ratio=0.6, grow_ratio=0.6)


@pytest.mark.parametrize('qpos, dofs', [([0, 1, 3, 4, 5, 6], list(range(6))),
                                        (list(range(6)), [0, 1, 3, 4, 5, 6])])
def test_ik_joints_out_of_order_are_refused(qpos, dofs):
  with pytest.raises(ValueError, match=r'^IK joints must be contiguous, got qpos \['):
    ik.DlsIkSolver(_PHYSICS.model.ptr, _PHYSICS.end_effector_id, qpos, dofs,
                   _PHYSICS.arm_joint_range)


# The differential step against the same arithmetic in numpy, from random states.

def _unit_vector(random):
  vector = random.normal(size=3)
  return vector / np.linalg.norm(vector)


def _oracle_step(joints, target, tool_axis, finger_axis, lambda2, lower, upper):
  """Returns (position error, axis error, joints after) of one damped step, in numpy."""
  model = _PHYSICS.model.ptr
  data = mujoco.MjData(model)
  data.qpos[:6] = joints
  mujoco.mj_forward(model, data)
  site = _PHYSICS.end_effector_id
  position, rotation = data.site_xpos[site].copy(), data.site_xmat[site].reshape(3, 3)
  tool_axis = np.asarray(tool_axis) / np.linalg.norm(tool_axis)
  finger_axis = np.asarray(finger_axis) / np.linalg.norm(finger_axis)
  tool_error = np.cross(tool_axis, rotation[:, 0])  # the tool axis is the site's -X
  finger_error = np.cross(rotation[:, 2], finger_axis)
  error = np.concatenate([target - position, tool_error + finger_error])
  jacobian = np.zeros((6, model.nv))
  mujoco.mj_jacSite(model, data, jacobian[:3], jacobian[3:], site)
  arm = jacobian[:, :6]
  step = arm.T @ np.linalg.solve(arm @ arm.T + lambda2 * np.eye(6), error)
  turn = np.linalg.norm(tool_error)  # 2 - it beyond a quarter turn: the tool points away
  tool = 2.0 - turn if np.dot(tool_axis, rotation[:, 0]) > 0.0 else turn
  return (np.linalg.norm(target - position), max(tool, np.linalg.norm(finger_error)),
          np.clip(joints + step, lower, upper))


@pytest.mark.parametrize('seed', range(40))
def test_a_differential_step_is_the_damped_least_squares_step_of_both_axes(seed):
  random = np.random.RandomState(seed)
  solver = ik.differential_arm_solver(_PHYSICS)
  lower, upper = _PHYSICS.arm_joint_range.T
  joints = random.uniform(lower, upper)
  solver.reset(joints)
  tool_axis = tuple(2.0 * _unit_vector(random))  # not unit: the solver normalises both
  finger_axis = tuple(3.0 * _unit_vector(random))
  target = _PHYSICS.end_effector_position() + random.uniform(-0.05, 0.05, 3)
  position_error, axis_error, after = _oracle_step(joints, target, tool_axis, finger_axis,
                                                   solver.lambda2, lower, upper)
  stepped = solver.step(target, tool_axis, finger_axis).copy()
  assert solver.stepped
  assert solver.position_error == pytest.approx(position_error, abs=1e-12)
  assert solver.axis_error == pytest.approx(axis_error, abs=1e-12)
  np.testing.assert_allclose(stepped, after, rtol=0, atol=1e-9)


def test_a_differential_step_within_both_tolerances_keeps_the_joints():
  solver = ik.differential_arm_solver(_PHYSICS)
  solver.reset(conftest.HOME_POSE)
  _PHYSICS.data.qpos[:6] = conftest.HOME_POSE
  _PHYSICS.forward()
  here = tuple(_PHYSICS.end_effector_position())
  tool_axis, finger_axis = tuple(_PHYSICS.tool_axis()), tuple(_PHYSICS.finger_axis())
  np.testing.assert_array_equal(solver.step(here, tool_axis, finger_axis), conftest.HOME_POSE)
  assert solver.stepped is False and solver.position_error < ik.POSITION_TOLERANCE
  shifted = (here[0] + 2 * ik.POSITION_TOLERANCE, here[1], here[2])
  solver.step(shifted, tool_axis, finger_axis)
  assert solver.stepped


# The push away from a joint limit: LIMIT_WEIGHT 0.3 at the limit, falling as the square of
# the distance to nothing at LIMIT_MARGIN, 15% of the range, from it.

@pytest.mark.parametrize('fraction, push', [
    (0.0, 0.3), (0.05, 0.3 * (0.10 / 0.15) ** 2), (0.15, 0.0), (0.5, 0.0), (0.85, 0.0),
    (0.95, -0.3 * (0.10 / 0.15) ** 2), (1.0, -0.3)])
def test_a_joint_near_a_limit_is_pushed_away_from_it(fraction, push):
  solver = ik.arm_solver(_PHYSICS)
  lower, upper = _PHYSICS.arm_joint_range.T
  middle = (lower + upper) / 2
  for joint in range(6):
    solver._qpos[:] = middle
    solver._qpos[joint] = lower[joint] + fraction * (upper[joint] - lower[joint])
    bias = np.full(6, 0.25)
    solver._add_limit_push(bias)
    expected = np.full(6, 0.25)
    expected[joint] += push
    np.testing.assert_allclose(bias, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize('seed', range(4))
def test_a_solve_to_a_tilted_tool_and_turned_fingers_holds_both_axes(seed):
  random = np.random.RandomState(seed)
  start = np.array(conftest.HOME_POSE) + random.uniform(-0.2, 0.2, 6)
  joints = start + random.uniform(-0.3, 0.3, 6)  # a reachable pose: its point and axes
  _PHYSICS.data.qpos[:6] = joints
  _PHYSICS.forward()
  target, tool_axis = _PHYSICS.end_effector_position(), _PHYSICS.tool_axis()
  finger_axis = _PHYSICS.finger_axis()
  assert abs(tool_axis[2]) < 0.99 and abs(finger_axis[2]) > 0.05  # tilted, not top-down
  result = _SOLVER.solve(start, target, tuple(tool_axis), tuple(finger_axis))
  assert result.converged, result
  position, axis = _tool_point(_PHYSICS, result.joint_positions)
  fingers = _PHYSICS.finger_axis()
  assert result.position_error == pytest.approx(np.linalg.norm(position - target), abs=1e-12)
  assert result.axis_error == pytest.approx(
      max(np.linalg.norm(np.cross(axis, tool_axis)), np.linalg.norm(np.cross(fingers, finger_axis))),
      abs=1e-12)


def test_a_differential_reset_keeps_the_joints_within_their_limits_and_forgets_the_step():
  solver = ik.differential_arm_solver(_PHYSICS)
  lower, upper = _PHYSICS.arm_joint_range.T
  solver.reset(conftest.HOME_POSE)
  solver.step(tuple(_PHYSICS.end_effector_position() + [0.01, 0.0, 0.0]), DOWN, (1.0, 0.0, 0.0))
  assert solver.stepped and solver.position_error > 0.0
  wide = np.where(np.arange(6) % 2, upper + 0.5, lower - 0.5)
  solver.reset(wide)
  np.testing.assert_array_equal(solver.joints, np.where(np.arange(6) % 2, upper, lower))
  assert solver.stepped is False
  assert solver.position_error == solver.axis_error == 0.0


def test_a_tool_axis_changed_in_place_is_read_again():
  solver = ik.differential_arm_solver(_PHYSICS)
  solver.reset(conftest.HOME_POSE)
  target = tuple(_PHYSICS.end_effector_position() + [0.01, 0.0, 0.0])
  axis = list(DOWN)
  solver.step(target, axis, (1.0, 0.0, 0.0))
  down = solver.axis_error
  solver.reset(conftest.HOME_POSE)
  axis[:] = (0.0, 0.6, -0.8)  # the same list, now tilted
  solver.step(target, axis, (1.0, 0.0, 0.0))
  assert solver.axis_error > down + 0.3


def test_a_solve_starts_from_its_initial_joints_kept_within_the_limits():
  lower, upper = _PHYSICS.arm_joint_range.T
  inside = np.where(np.arange(6) % 2, upper, lower)
  _PHYSICS.data.qpos[:6] = inside
  _PHYSICS.forward()
  target = _PHYSICS.end_effector_position()
  result = _SOLVER.solve(np.where(np.arange(6) % 2, upper + 0.5, lower - 0.5), target)
  assert result.converged and result.iterations == 0  # at the limits it is there already
  np.testing.assert_array_equal(result.joint_positions, inside)


def test_a_tracking_solver_predicts_by_default_and_a_fresh_solver_steps_nowhere():
  assert ik.TrackingSolver(ik.arm_solver(_PHYSICS)).predict is True
  step = np.full(6, 7.0)
  ik.arm_solver(_PHYSICS).position_step(np.array([0.01, 0.0, 0.0]), step)
  np.testing.assert_array_equal(step, np.zeros(6))  # no Jacobian yet: no step


def _combined_error(joints, target, tool_axis, finger_axis):
  """The squared error the differential solver judges a step by: the position's and the sum
  of both axes' turns, in numpy."""
  model = _PHYSICS.model.ptr
  data = mujoco.MjData(model)
  data.qpos[:6] = joints
  mujoco.mj_kinematics(model, data)
  site = _PHYSICS.end_effector_id
  rotation = data.site_xmat[site].reshape(3, 3)
  turn = np.cross(tool_axis, rotation[:, 0]) + np.cross(rotation[:, 2], finger_axis)
  return float(np.sum((target - data.site_xpos[site]) ** 2) + np.sum(turn ** 2))


def test_the_damping_grows_fourfold_past_81_percent_left_and_falls_fourfold_below_25():
  least, most = ik.DIFFERENTIAL_DAMPING ** 2, ik.DIFFERENTIAL_MAX_DAMPING ** 2
  seen = set()
  for seed in range(30):
    random = np.random.RandomState(seed)
    solver = ik.differential_arm_solver(_PHYSICS)
    lower, upper = _PHYSICS.arm_joint_range.T
    joints = random.uniform(lower, upper)
    solver.reset(joints)
    tool_axis, finger_axis = _unit_vector(random), _unit_vector(random)
    target = _PHYSICS.end_effector_position() + random.uniform(-0.3, 0.3, 3)
    expected = least
    for _ in range(6):
      before = _combined_error(joints, target, tool_axis, finger_axis)
      joints = solver.step(tuple(target), tuple(tool_axis), tuple(finger_axis)).copy()
      assert solver.lambda2 == pytest.approx(expected, rel=1e-12), seed  # judged the step before
      ratio2 = _combined_error(joints, target, tool_axis, finger_axis) / before
      if ratio2 > 0.9 ** 2 and expected < most:
        expected, change = min(most, 4.0 * expected), 'grows'
      elif ratio2 < 0.5 ** 2 and expected > least:
        expected, change = max(least, expected / 4.0), 'falls'
      else:
        change = 'stays'
      seen.add(change)
  assert seen == {'grows', 'falls', 'stays'}


def test_a_position_only_solve_is_drawn_towards_the_joints_centres(monkeypatch):
  lower, upper = _PHYSICS.arm_joint_range.T
  centres = (lower + upper) / 2
  start = centres + np.where(np.arange(6) % 2, 0.3, -0.3)
  _PHYSICS.data.qpos[:6] = start
  _PHYSICS.forward()
  target = _PHYSICS.end_effector_position() + [0.03, -0.02, 0.01]
  drawn = ik.arm_solver(_PHYSICS).solve(start, target)
  monkeypatch.setattr(ik, 'CENTER_WEIGHT', 0.0)
  free = ik.arm_solver(_PHYSICS).solve(start, target)
  assert drawn.converged and free.converged
  # The redundant joints move towards the middle of their ranges as the point is reached.
  assert (np.linalg.norm(drawn.joint_positions - centres)
          < np.linalg.norm(free.joint_positions - centres) - 0.01)


@pytest.mark.parametrize('seed', range(4))
def test_one_position_only_iteration_is_the_damped_step_plus_the_projected_pull(seed):
  random = np.random.RandomState(seed)
  lower, upper = _PHYSICS.arm_joint_range.T
  centres = (lower + upper) / 2
  start = centres + random.uniform(-0.3, 0.3, 6) * (upper - lower)  # clear of the limits' push
  model = _PHYSICS.model.ptr
  data = mujoco.MjData(model)
  data.qpos[:6] = start
  mujoco.mj_forward(model, data)
  site = _PHYSICS.end_effector_id
  target = data.site_xpos[site] + random.uniform(-0.03, 0.03, 3)
  jacobian = np.zeros((3, model.nv))
  mujoco.mj_jacSite(model, data, jacobian, None, site)
  arm = jacobian[:, :6]
  damped = np.linalg.inv(arm @ arm.T + ik.DAMPING ** 2 * np.eye(3))
  step = ik.STEP_SIZE * arm.T @ damped @ (target - data.site_xpos[site])
  pull = ik.CENTER_WEIGHT * (centres - start)
  for _ in range(2):  # the damped projector, twice
    pull = pull - arm.T @ damped @ arm @ pull
  result = ik.arm_solver(_PHYSICS, max_iterations=1).solve(start, target)
  assert result.iterations == 1
  np.testing.assert_allclose(result.joint_positions, np.clip(start + step + pull, lower, upper),
                             rtol=0, atol=1e-12)


def test_a_solve_that_goes_non_finite_stops_where_it_was():
  result = _SOLVER.solve(conftest.HOME_POSE, (math.nan, 0.2, 0.1))
  assert not result.converged and result.iterations == 0
  np.testing.assert_array_equal(result.joint_positions, conftest.HOME_POSE)


def test_a_tool_axis_out_of_reach_stalls_the_solve_early():
  _PHYSICS.data.qpos[:6] = conftest.HOME_POSE
  _PHYSICS.forward()
  here = _PHYSICS.end_effector_position()
  up = (0.0, 0.6, 0.8)  # the tool cannot point so far up from where it is
  stalling = ik.arm_solver(_PHYSICS, stall_ratio=0.99).solve(conftest.HOME_POSE, here, up)
  full = _SOLVER.solve(conftest.HOME_POSE, here, up)
  assert not stalling.converged and not full.converged
  assert full.iterations == ik.MAX_ITERATIONS and stalling.iterations < ik.MAX_ITERATIONS / 3


def test_a_tool_axis_opposite_its_target_is_no_solution_and_reads_the_largest_error():
  _PHYSICS.data.qpos[:6] = conftest.HOME_POSE
  _PHYSICS.forward()
  here, down = _PHYSICS.end_effector_position(), _PHYSICS.tool_axis()
  assert down[2] < -0.99
  up = tuple(-down)  # |axis x target| is 0 here, as it is on target
  result = _SOLVER.solve(conftest.HOME_POSE, here, up)
  assert not result.converged and result.iterations == ik.MAX_ITERATIONS
  solver = ik.differential_arm_solver(_PHYSICS)
  solver.reset(conftest.HOME_POSE)
  solver.step(tuple(here), up, tuple(_PHYSICS.finger_axis()))
  assert solver.stepped and solver.axis_error == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize('angle', [0.3, 1.2, 1.9, 2.8])
def test_the_tool_axis_error_grows_with_the_angle_past_a_quarter_turn(angle):
  _PHYSICS.data.qpos[:6] = conftest.HOME_POSE
  _PHYSICS.forward()
  here, down = _PHYSICS.end_effector_position(), _PHYSICS.tool_axis()
  side = np.cross(down, [1.0, 0.0, 0.0])
  side /= np.linalg.norm(side)
  target = math.cos(angle) * down + math.sin(angle) * side  # `angle` from the tool's axis
  solver = ik.differential_arm_solver(_PHYSICS)
  solver.reset(conftest.HOME_POSE)
  solver.step(tuple(here), tuple(target), tuple(_PHYSICS.finger_axis()))
  expected = math.sin(angle) if angle <= math.pi / 2 else 2.0 - math.sin(angle)
  assert solver.axis_error == pytest.approx(expected, abs=1e-9)


def test_a_solves_reported_errors_are_those_of_its_joints_whatever_the_axes():
  lower, upper = _PHYSICS.arm_joint_range.T
  solver = ik.arm_solver(_PHYSICS, max_iterations=1)
  beyond = 0
  for seed in range(40):
    random = np.random.RandomState(seed)
    start = random.uniform(lower, upper)
    tool_axis, finger_axis = 2.0 * _unit_vector(random), 3.0 * _unit_vector(random)
    target = random.uniform(-0.3, 0.3, 3) + [0.2, 0.3, 0.2]
    result = solver.solve(start, target, tuple(tool_axis), tuple(finger_axis))
    position_error, axis_error, _ = _oracle_step(result.joint_positions, target, tool_axis,
                                                 finger_axis, 1.0, lower, upper)
    assert result.position_error == pytest.approx(position_error, abs=1e-12), seed
    assert result.axis_error == pytest.approx(axis_error, abs=1e-12), seed
    beyond += axis_error > 1.0
  assert 5 <= beyond <= 35  # tool axes on both sides of a quarter turn from their targets
