"""The action modes: joint targets and Cartesian steps mapped onto the arm, bad actions refused,
and ee_delta's differential IK, which replaced the solve to convergence: it tracks the
references within the tolerances stated before it, keeps the tool pointing down, settles
towards references out of reach instead of swinging, and its finger reference cannot wind
the wrist over."""

import copy
import math
import pickle

import mujoco
import numpy as np
import pytest

from cx4_suite import episodes
from cx4_suite import errors
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import suite
from cx4_suite.tasks import actions

# Stated before the change (BENCHMARKS.md): per step, the servo targets' tool point within
# 0.5 mm of the reference, 0.25 mm on average over an expert episode; both axes within 0.01
# (|axis x target|) at every step, also where the reference is out of reach.
TARGET_TOLERANCE = 5e-4  # m
TARGET_MEAN_TOLERANCE = 2.5e-4  # m
AXIS_TOLERANCE = 0.01
TOOL_LAG_TOLERANCE = 3e-4  # m, the tool's own mean distance from its reference, against before


def _load(task='pick_place', method=None, **kwargs):
  if task != 'reach' and task != 'hold':
    kwargs.setdefault('controller', 'agent')
  saved = actions.IK_METHOD
  actions.IK_METHOD = method or saved
  try:
    return suite.load('cx4', task, task_kwargs={'action': 'ee_delta', **kwargs})
  finally:
    actions.IK_METHOD = saved


def _errors(env, data):
  """(targets' tool point from the reference, largest axis error, tool from the reference)
  after the step just taken."""
  physics, mode = env.physics, env.task.actions
  site = physics.end_effector_id
  reference = np.array(mode.reference)
  data.qpos[:6] = physics.data.ctrl[:6]
  mujoco.mj_kinematics(physics.model.ptr, data)
  matrix = data.site_xmat[site].reshape(3, 3)
  axis = max(np.linalg.norm(np.cross(-matrix[:, 0], model.TOP_DOWN_AXIS)),
             np.linalg.norm(np.cross(matrix[:, 2], mode.finger_reference)))
  return (np.linalg.norm(data.site_xpos[site] - reference), axis,
          np.linalg.norm(physics.end_effector_position() - reference))


def _episode(env, policy):
  """Runs an episode; returns its per-step errors as three arrays and the metrics."""
  data = mujoco.MjData(env.physics.model.ptr)
  rows = []
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(policy(time_step))
    rows.append(_errors(env, data))
  return (*np.array(rows).T, env.task.episode_metrics(env.physics))


def _random_policy(env, seed=0):
  spec = env.action_spec()
  random = np.random.RandomState(seed)
  return lambda time_step: random.uniform(spec.minimum, spec.maximum)


def test_ee_delta_is_differential_by_default():
  env = _load()
  assert env.task.actions.ik_method == 'differential'
  assert isinstance(env.task.actions.solver, ik.DifferentialSolver)
  with pytest.raises(ValueError, match='ik_method'):
    actions.EndEffectorDeltaActions(env.physics, ik_method='iterated')


@pytest.mark.parametrize('task,kwargs', [
    ('pick_place', {}), ('pick_place', {'randomize': True, 'random': 1}),
    ('stack', {'randomize': True, 'random': 2}), ('reach', {'random': 0})])
def test_the_servo_targets_track_the_expert_references_within_the_tolerance(task, kwargs):
  env = _load(task, **kwargs)
  targets, axes, _, metrics = _episode(env, episodes.expert_policy(env))
  assert metrics['success']
  assert targets.max() <= TARGET_TOLERANCE
  assert targets.mean() <= TARGET_MEAN_TOLERANCE
  assert axes.max() <= AXIS_TOLERANCE


def test_the_tool_follows_the_reference_as_closely_as_with_converged_solves():
  lags = []
  for method in actions.IK_METHODS:
    env = _load(method=method)
    _, _, tool, metrics = _episode(env, episodes.expert_policy(env))
    assert metrics['success']
    lags.append((tool.mean(), tool.max()))
  (mean, worst), (mean_before, worst_before) = lags
  assert abs(mean - mean_before) <= TOOL_LAG_TOLERANCE
  assert abs(worst - worst_before) <= TOOL_LAG_TOLERANCE


def test_under_a_random_policy_the_tool_points_down_and_the_targets_do_not_swing():
  env = _load(time_limit=6.0)
  errors = _episode(env, _random_policy(env))
  assert errors[1].max() <= AXIS_TOLERANCE  # references out of reach much of the time
  # The joint targets move on average less than the converged solves moved them (0.13 rad a
  # step, flickering between stalled iterates); a full step that swung across the stretched
  # arm's singularity every step moved them 0.4 rad.
  env = _load(time_limit=6.0)
  policy = _random_policy(env)
  time_step = env.reset()
  last, moves = env.physics.data.ctrl[:6].copy(), []
  while not time_step.last():
    time_step = env.step(policy(time_step))
    moves.append(np.abs(env.physics.data.ctrl[:6] - last).max())
    last = env.physics.data.ctrl[:6].copy()
  assert np.mean(moves) < 0.05


def _held_out_of_reach(steps=60):
  """Drives the reference out past the stretched arm and holds it there; returns the joint
  targets of the last steps."""
  env = _load('reach', random=0, terminate_on_success=False)
  env.reset()
  radial = env.physics.end_effector_position()[:2] - np.array(model.BASE_XY)
  radial /= np.linalg.norm(radial)
  push = np.array([radial[0], radial[1], 0.0, 0.0, -1.0])
  targets = []
  for _ in range(steps):
    env.step(push)
    targets.append(env.physics.data.ctrl[:6].copy())
  return env, np.array(targets)


def test_a_reference_out_of_reach_settles_the_targets_instead_of_swinging_them():
  env, targets = _held_out_of_reach()
  solver = env.task.actions.solver
  assert solver.position_error > 0.01  # out of reach: the reference leads by centimetres
  assert solver.lambda2 > ik.DIFFERENTIAL_DAMPING ** 2  # the damping grew
  assert np.abs(np.diff(targets[-10:], axis=0)).max() < 0.02


def test_without_the_adaptive_damping_the_targets_swing(monkeypatch):
  """The test above could fail: with the damping held at its least, full steps towards a
  reference beyond the stretched arm overshoot the singularity, back and forth."""
  make = ik.differential_arm_solver
  monkeypatch.setattr(ik, 'differential_arm_solver',
                      lambda physics: make(physics, max_damping=ik.DIFFERENTIAL_DAMPING))
  _, targets = _held_out_of_reach()
  assert np.abs(np.diff(targets[-10:], axis=0)).max() > 0.1


def _turned_past_the_wrist(steps=150):
  """Turns the finger reference at full rate for `steps` steps; returns the finger
  reference's lead over the fingers' axis and the wrist's target, per step."""
  env = _load('reach', random=0, terminate_on_success=False, time_limit=6.0)
  env.reset()
  mode = env.task.actions
  leads, wrist = [], []
  for _ in range(steps):
    env.step(np.array([0.0, 0.0, 0.0, 1.0, -1.0]))
    axis = env.physics.finger_axis()
    reference = mode.finger_reference
    leads.append(math.atan2(axis[0] * reference[1] - axis[1] * reference[0],
                            axis[0] * reference[0] + axis[1] * reference[1]))
    wrist.append(float(env.physics.data.ctrl[5]))
  return np.array(leads), np.array(wrist)


def test_the_finger_reference_cannot_wind_the_wrist_over():
  leads, wrist = _turned_past_the_wrist()
  low, high = -math.pi, math.pi  # joint_j6's range
  assert wrist.max() >= high - 0.05 or wrist.min() <= low + 0.05  # turned to its limit
  # Held within MAX_YAW_LEAD of the fingers when set; they move a little in the step after.
  assert np.abs(leads).max() <= actions.MAX_YAW_LEAD + 0.05
  assert np.abs(np.diff(wrist)).max() < 0.2  # no flip through the other side


def test_without_the_yaw_lead_limit_the_reference_winds_on(monkeypatch):
  monkeypatch.setattr(actions, 'MAX_YAW_LEAD', math.inf)
  leads, _ = _turned_past_the_wrist()
  assert np.abs(leads).max() > 1.0


def test_the_first_step_and_a_standing_reference_keep_the_targets_still():
  env = _load('hold')
  env.reset()
  start = env.physics.arm_joint_positions()
  for _ in range(5):
    env.step(np.array([0.0, 0.0, 0.0, 0.0, -1.0]))
  # The references start where the tool is: nothing to solve, the targets stay the joints.
  np.testing.assert_allclose(env.physics.data.ctrl[:6], start, atol=1e-3)
  assert not env.task.actions.solver.stepped


def _solver_and_targets():
  env = _load()
  env.reset()
  physics = env.physics
  solver = ik.differential_arm_solver(physics)
  solver.reset(physics.arm_joint_positions())
  start = physics.end_effector_position()
  axis = tuple(physics.finger_axis())
  return solver, [start + [0.003 * k, -0.002 * k, 0.001 * k] for k in range(1, 31)], axis


def test_a_target_that_stops_is_reached_within_the_tolerances_in_a_few_steps():
  solver, targets, axis = _solver_and_targets()
  for target in targets:
    solver.step(target, model.TOP_DOWN_AXIS, axis)
  for _ in range(4):
    solver.step(targets[-1], model.TOP_DOWN_AXIS, axis)
  solver.step(targets[-1], model.TOP_DOWN_AXIS, axis)
  assert not solver.stepped  # within the tolerances: no step taken
  assert solver.position_error < ik.POSITION_TOLERANCE
  assert solver.axis_error < ik.AXIS_TOLERANCE


@pytest.mark.parametrize('duplicate', [copy.deepcopy, lambda s: pickle.loads(pickle.dumps(s))])
def test_a_copied_solver_steps_on_bit_for_bit(duplicate):
  solver, targets, axis = _solver_and_targets()
  for target in targets[:15]:
    solver.step(target, model.TOP_DOWN_AXIS, axis)
  twin = duplicate(solver)
  for target in targets[15:]:
    np.testing.assert_array_equal(solver.step(target, model.TOP_DOWN_AXIS, axis).copy(),
                                  twin.step(target, model.TOP_DOWN_AXIS, axis).copy())
  assert solver.lambda2 == twin.lambda2


def test_an_ee_delta_episode_repeats_bit_for_bit_after_reset():
  env = _load(time_limit=2.0)
  runs = []
  for _ in range(2):
    policy = _random_policy(env)
    time_step, controls = env.reset(), []
    while not time_step.last():
      time_step = env.step(policy(time_step))
      controls.append(env.physics.data.ctrl.copy())
    runs.append(np.array(controls))
  np.testing.assert_array_equal(runs[0], runs[1])


def test_a_solver_for_a_site_that_other_joints_move_is_refused():
  env = _load()
  physics = env.physics
  with pytest.raises(ValueError, match=r'^dofs \[8, 9, 10, 11, 12, 13\] move the site; the'
                                       r' solver controls dofs 0 to 5$'):
    ik.DifferentialSolver(physics.model.ptr, physics.object_ids().site, physics.arm_qpos_adr,
                          physics.arm_dof_adr, physics.arm_joint_range)


def _agent_env(task_name, kwargs, **more):
  """Returns agent task `task_name` made with `kwargs` and `more`."""
  return suite.load('cx4', task_name, task_kwargs={**kwargs, **more})


def test_both_action_modes_take_values_in_minus_one_to_one():
  for mode, size in (('joint', 7), ('ee_delta', 5)):
    env = _agent_env('pick_place', {'controller': 'agent', 'action': mode})
    spec = env.action_spec()
    assert spec.shape == (size,) and spec.dtype == np.float64
    np.testing.assert_array_equal(spec.minimum, -1.0)
    np.testing.assert_array_equal(spec.maximum, 1.0)
    env.reset()
    for bound in (-1.0, 1.0):
      env.step(np.full(size, bound, dtype=np.float32))
      env.step(np.full(size, bound, dtype=np.float64))
    with pytest.raises(errors.InvalidActionError, match=r'outside its range \[-1, 1\]'):
      env.step(np.full(size, 1.0 + 1e-6))


def test_joint_actions_map_onto_the_control_ranges():
  env = _agent_env('hold', {})
  env.reset()
  env.step(np.array([-1.0, 1.0, 0.0, 0.5, -0.5, 1.0, 1.0]))
  ranges = env.physics.model.actuator_ctrlrange
  targets = env.physics.data.ctrl
  np.testing.assert_allclose(targets[0], ranges[0, 0])
  np.testing.assert_allclose(targets[1], ranges[1, 1])
  np.testing.assert_allclose(targets[2], ranges[2].mean())
  np.testing.assert_allclose(targets[3], ranges[3, 0] + 0.75 * np.ptp(ranges[3]))
  np.testing.assert_allclose(targets[6:8], ranges[6, 1])  # the fingers fully open


def test_joint_actions_write_the_mappings_values_bit_for_bit_and_follow_a_copy():
  """The per-step write equals `_to_range` of each value, in the physics stepped (a copy's
  own, not the original's)."""
  env = _agent_env('pick_place', {'controller': 'agent'})
  env.reset()
  action = np.random.RandomState(4).uniform(-1.0, 1.0, 7)
  ranges = env.physics.model.actuator_ctrlrange
  twin = copy.deepcopy(env)
  for stepped in (env, twin):
    before = env.physics.data.ctrl.copy()
    stepped.step(action)
    ctrl = stepped.physics.data.ctrl
    np.testing.assert_array_equal(ctrl[:6], actions._to_range(action[:6], ranges[:6, 0],
                                                               ranges[:6, 1]))
    assert ctrl[6] == ctrl[7] == actions._to_range(action[6], 0.0, ranges[6, 1])
    if stepped is twin:  # the original's controls stayed as its own step left them
      np.testing.assert_array_equal(env.physics.data.ctrl, before)


def test_a_cartesian_step_moves_the_tool_that_far_with_the_tool_down():
  env = _agent_env('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  start = env.physics.end_effector_position()
  action = np.array([0.25, -0.125, 0.0, 0.0, -1.0])  # 0.25 m/s: the tool keeps within MAX_LEAD
  for _ in range(20):
    env.step(action)
  for _ in range(25):
    env.step(np.array([0.0, 0.0, 0.0, 0.0, -1.0]))  # hold still and settle
  moved = env.physics.end_effector_position() - start
  # Twenty steps of a[:3] * MAX_STEP move the reference 0.1 m and -0.05 m; the tool follows.
  np.testing.assert_allclose(moved, [20 * 0.25 * actions.MAX_STEP, -20 * 0.125 * actions.MAX_STEP,
                                     0.0], atol=2e-3)
  np.testing.assert_allclose(env.physics.tool_axis(), [0, 0, -1], atol=0.01)


def test_a_yaw_action_turns_the_fingers_about_the_vertical():
  env = _agent_env('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  before = env.physics.finger_axis()
  for _ in range(5):
    env.step(np.array([0.0, 0.0, 0.0, 1.0, -1.0]))
  for _ in range(25):
    env.step(np.array([0.0, 0.0, 0.0, 0.0, -1.0]))
  after = env.physics.finger_axis()
  turned = np.arctan2(np.cross(before, after)[2], np.dot(before, after))
  assert turned == pytest.approx(5 * actions.MAX_YAW, abs=0.01)


def test_the_reference_does_not_wind_up_past_its_lead():
  env = _agent_env('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  for _ in range(30):
    tool = env.physics.end_effector_position()  # where the reference is held against
    env.step(np.array([0.0, 0.0, -1.0, 0.0, -1.0]))  # down, into the floor and beyond
  task_actions = env.task.actions
  assert np.linalg.norm(task_actions.reference - tool) <= actions.MAX_LEAD + 1e-12
  # Thirty full steps would have put it 0.6 m down; the arm barely moves against the floor.
  lead = np.linalg.norm(task_actions.reference - env.physics.end_effector_position())
  assert lead == pytest.approx(actions.MAX_LEAD, abs=1e-3)
  for _ in range(round(2 * actions.MAX_LEAD / actions.MAX_STEP)):  # as far up as it led down
    env.step(np.array([0.0, 0.0, 1.0, 0.0, -1.0]))
  assert task_actions.reference[2] > env.physics.end_effector_position()[2]  # up at once


def _pushed_into_the_floor(steps=30):
  """The tool point (m) after `steps` full steps down from reach's start, ee_delta mode."""
  env = _agent_env('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  for _ in range(steps):
    env.step(np.array([0.0, 0.0, -1.0, 0.0, -1.0]))
  return env.physics.end_effector_position()


def test_a_converged_solve_towards_an_unreachable_reference_stops_once_it_stalls(monkeypatch):
  """ee_delta's solve to convergence every step (IK_METHOD 'converged', what it did before
  the differential IK, which the benchmark compares)."""
  monkeypatch.setattr(actions, 'IK_METHOD', 'converged')
  iterations = []
  solve = ik.DlsIkSolver.solve

  def counting(self, *args, **kwargs):
    result = solve(self, *args, **kwargs)
    iterations.append((result.iterations, result.converged))
    return result

  monkeypatch.setattr(ik.DlsIkSolver, 'solve', counting)
  stalled = _pushed_into_the_floor()
  assert not any(converged for _, converged in iterations[-10:])  # the floor is out of reach
  assert max(count for count, _ in iterations[-10:]) <= 5
  # Full solves (300 iterations each) take the arm to nearly the same place, pressed on the
  # floor (3.4 mm apart after 30 steps).
  monkeypatch.setattr(actions, 'IK_STALL_RATIO', None)
  iterations.clear()
  full = _pushed_into_the_floor()
  assert [count for count, _ in iterations[-10:]] == [ik.MAX_ITERATIONS] * 10
  np.testing.assert_allclose(stalled, full, atol=4e-3)
  # The differential IK, one step a control step, presses the tool to nearly the same place.
  monkeypatch.setattr(actions, 'IK_METHOD', 'differential')
  np.testing.assert_allclose(_pushed_into_the_floor(), full, atol=4e-3)


def test_a_masked_action_is_refused_not_read_past_its_mask():
  env = _agent_env('pick_place', {'controller': 'agent'})
  env.reset()
  masked = np.ma.array([5.0, 0, 0, 0, 0, 0, 0], mask=[1, 0, 0, 0, 0, 0, 0])
  with pytest.raises(errors.InvalidActionError, match='masked array'):
    env.step(masked)


# ---- ee_delta's geometry, one rule at a time -----------------------------------------------

def _turn(angle):
  return (math.cos(angle), math.sin(angle), 0.0)


def _angle(vector):
  return math.atan2(vector[1], vector[0])


def test_the_finger_reference_starts_along_the_fingers_horizontal_axis():
  env = _load()
  env.reset()
  physics = env.physics
  physics.data.qpos[3:6] = (0.4, -0.4, 0.9)  # the wrist turned and the tool tilted
  physics.forward()
  axis = physics.finger_axis()
  assert abs(axis[2]) > 0.1 and abs(axis[1]) > 0.1  # out of the plane, off the x axis
  mode = env.task.actions
  mode.reset(physics)
  norm = math.hypot(axis[0], axis[1])
  np.testing.assert_allclose(mode.finger_reference, (axis[0] / norm, axis[1] / norm, 0.0),
                             rtol=0, atol=1e-15)
  np.testing.assert_array_equal(mode.reference, physics.end_effector_position())


@pytest.mark.parametrize('lead', [0.5, -0.5, 2.5, -2.5])
def test_a_finger_reference_too_far_ahead_is_held_max_yaw_lead_from_the_fingers(lead):
  fingers = (0.48, 0.64, 0.6)  # tilted: its horizontal part (0.6, 0.8) is 0.8 long
  heading = _angle(fingers)
  held = actions._led(_turn(heading + lead), fingers)
  np.testing.assert_allclose(held, _turn(heading + math.copysign(actions.MAX_YAW_LEAD, lead)),
                             rtol=0, atol=1e-15)


@pytest.mark.parametrize('lead', [0.0, 0.29, -0.29])
def test_a_finger_reference_within_its_lead_is_kept_as_it_is(lead):
  fingers = (0.48, 0.64, 0.6)
  reference = _turn(_angle(fingers) + lead)
  assert actions._led(reference, fingers) is reference


@pytest.mark.parametrize('turn, expected', [
    (0.4, 0.4), (-0.4, -0.4), (1.2, 1.2), (-1.2, -1.2),  # within a quarter turn: as it is
    (2.0, 2.0 - math.pi), (-2.0, -2.0 + math.pi),  # beyond: the opposite axis grips alike
])
def test_the_yaw_between_two_axes_is_the_smaller_turn_of_a_symmetric_grip(turn, expected):
  start = 0.7
  direction, target = _turn(start), _turn(start + turn)
  assert actions._yaw_between(direction, target) == pytest.approx(expected, abs=1e-12)
  # Lengths do not matter, only directions.
  assert actions._yaw_between([2 * v for v in direction], [3 * v for v in target]) == (
      pytest.approx(expected, abs=1e-12))


def test_a_quarter_turn_exactly_is_taken_as_it_is():
  assert actions._yaw_between((1.0, 0.0), (0.0, 1.0)) == math.pi / 2
  assert actions._yaw_between((1.0, 0.0), (0.0, -1.0)) == -math.pi / 2


def test_the_experts_ee_delta_action_turns_by_the_yaw_over_max_yaw_and_not_without_an_axis():
  env = _load()
  env.reset()
  mode = env.task.actions
  reference = list(env.physics.end_effector_position())
  position = [reference[0] + 0.5 * mode.max_step, reference[1], reference[2] - 2 * mode.max_step]
  unturned = mode.action_for(position, None, 0.0, reference, (1.0, 0.0))
  np.testing.assert_allclose(unturned, [0.5, 0.0, -1.0, 0.0, -1.0], rtol=0, atol=1e-12)
  assert unturned[3] == 0.0
  half = mode.action_for(position, _turn(0.5 * actions.MAX_YAW)[:2], 0.0, reference, (1.0, 0.0))
  assert half[3] == pytest.approx(0.5, abs=1e-12)
  far = mode.action_for(position, _turn(1.0)[:2], 0.0, reference, (1.0, 0.0))
  assert far[3] == 1.0  # 1 rad is many steps: one full turn of MAX_YAW now


def test_a_reference_that_led_too_far_sideways_is_drawn_back_to_max_lead():
  env = _load()
  env.reset()
  mode = env.task.actions
  tool = env.physics.end_effector_position().tolist()
  mode.reference = [tool[0] + 0.03, tool[1] + 0.2, tool[2] - 0.01]  # 0.2 m ahead, mostly in y
  mode.apply(np.zeros(5), env.physics)
  lead = np.subtract(mode.reference, tool)
  assert np.linalg.norm(lead) == pytest.approx(actions.MAX_LEAD, abs=1e-12)
  np.testing.assert_allclose(lead / actions.MAX_LEAD, np.array([0.03, 0.2, -0.01]) / math.sqrt(
      0.03 ** 2 + 0.2 ** 2 + 0.01 ** 2), rtol=0, atol=1e-12)


def test_ee_deltas_finger_opening_maps_minus_one_to_one_onto_the_travel():
  env = _load()
  env.reset()
  mode = env.task.actions
  for grip, fraction in ((-1.0, 0.0), (0.5, 0.75), (1.0, 1.0)):
    opening = mode.apply(np.array([0.0, 0.0, 0.0, 0.0, grip]), env.physics)
    assert opening == pytest.approx(fraction * mode.travel, abs=1e-15)
    np.testing.assert_array_equal(env.physics.data.ctrl[6:8], [opening, opening])


def test_a_converged_ee_delta_solves_its_first_step_and_each_moved_reference_only(monkeypatch):
  env = _load(method='converged')
  env.reset()
  solver = env.task.actions.solver
  solves = []
  solve = solver.solve
  monkeypatch.setattr(solver, 'solve', lambda *args: solves.append(args) or solve(*args))
  still = np.array([0.0, 0.0, 0.0, 0.0, -1.0])
  env.step(still)
  assert len(solves) == 1  # the first step solves, though its reference has not moved
  env.step(still)
  assert len(solves) == 1  # a standing reference keeps its solution
  env.step(np.array([0.0, 0.0, 0.0, 0.5, -1.0]))  # the finger reference turns
  env.step(np.array([0.4, 0.0, 0.0, 0.0, -1.0]))  # the point moves
  assert len(solves) == 3
  env.reset()
  env.step(still)
  assert len(solves) == 4  # and the first step of the next episode


def test_joint_mode_asks_for_targets_beyond_the_limits_at_the_bounds():
  env = _agent_env('pick_place', {'controller': 'agent'}, random=0)
  mode = env.task.actions
  low, high = env.physics.arm_joint_range.T
  action = mode.action_for(np.where(np.arange(6) % 2, high + 0.5, low - 0.5), 0.0)
  np.testing.assert_array_equal(action[:6], [-1.0, 1.0] * 3)


def test_an_action_modes_options_reach_it_and_its_spec_names_its_entries():
  physics = _load().physics
  assert actions.make('ee_delta', physics, max_step=0.01).max_step == 0.01
  assert actions.make('ee_delta', physics).spec.name.split('\t') == list(actions.EE_DELTA_NAMES)
  assert actions.make('joint', physics).spec.name.split('\t') == list(actions.JOINT_NAMES)


def test_an_action_modes_observations_are_laid_out_by_their_sizes():
  laid = actions._observations((('a', 1), ('b', 2), ('c', 3)), (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))
  assert list(laid) == ['a', 'b', 'c']
  for name, values in (('a', [1.0]), ('b', [2.0, 3.0]), ('c', [4.0, 5.0, 6.0])):
    np.testing.assert_array_equal(laid[name], values)
