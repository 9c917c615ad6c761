"""The pick-and-place state machine's transitions, on a kinematic stand-in for the physics.

The stand-in's tool point is where the machine last commanded it, its fingers open
as commanded at once, and a held object moves with the tool: every transition can
be counted to the control step, without MuJoCo's dynamics in the way.
"""


import numpy as np
import pytest

from cx4_suite import fsm
from cx4_suite import grasp
from cx4_suite import motion
from cx4_suite import plans
from cx4_suite import trajectory
from cx4_suite.plans import geometry
from cx4_suite.plans import timing

from kinematic import DT, GOAL, HALF, OBJECT, OPEN, START  # pylint: disable=wrong-import-order
from kinematic import KinematicPhysics  # pylint: disable=wrong-import-order
from kinematic import new_machine as _machine  # pylint: disable=wrong-import-order


def _run(machine, physics, limit=5000):
  """Steps until DONE or FAILED; returns every (state before the step, command) pair."""
  log = []
  while not (machine.done or machine.failed) and len(log) < limit:
    state = machine.state
    command = machine.step(physics)
    physics.apply(command)
    log.append((state, command))
  return log


def _durations(log):
  """Returns [(state, control steps spent in it)] in order."""
  runs = []
  for state, _ in log:
    if runs and runs[-1][0] == state:
      runs[-1][1] += 1
    else:
      runs.append([state, 1])
  return [tuple(run) for run in runs]


def _segment_steps(start, end, params):
  return motion.Segment(start, end - start, params.profile, params.limits, DT).n_steps


def test_the_fourteen_states_follow_each_other_each_for_its_time():
  machine, physics = _machine()
  params = machine.params
  log = _run(machine, physics)
  assert machine.visited == list(fsm.STATES)
  durations = dict(_durations(log))
  dwell = round(params.dwell / DT)
  grip = round(params.grip_time / DT)
  assert all(durations[state] == dwell for state in fsm.STATES if state.startswith('DWELL'))
  assert durations[fsm.GRASP] == grip and durations[fsm.RELEASE] == grip
  approach_end = OBJECT + params.approach_height * geometry.UP
  grasp_point = OBJECT + params.grasp_height * geometry.UP
  assert durations[fsm.APPROACH] == _segment_steps(START, approach_end, params)
  assert durations[fsm.DESCEND] == _segment_steps(approach_end, grasp_point, params)
  lifted = grasp_point + params.lift_height * geometry.UP
  assert durations[fsm.LIFT] == _segment_steps(grasp_point, lifted, params)
  carried = GOAL + params.carry_height * geometry.UP
  assert durations[fsm.MOVE] == _segment_steps(lifted, carried, params)
  plan = plans.pick_and_place()
  where = geometry.Layout({'target_object': (OBJECT, HALF)}, {'goal_position': GOAL})
  assert len(log) == timing.planned_steps(plan, params, START,
                                         geometry.waypoints(plan, params, where), DT)


def test_commands_solve_only_while_moving_and_weld_once_each_way():
  machine, physics = _machine()
  log = _run(machine, physics)
  for state, command in log:
    assert command.solve == (state in fsm.MOTIONS)
  starts = [i for i, (_, command) in enumerate(log) if command.step == 1]
  assert [log[i][0] for i in starts] == [state for state in fsm.STATES if state in fsm.MOTIONS]
  activations = [state for state, command in log if command.activate_weld]
  releases = [state for state, command in log if command.release_weld]
  assert activations == [fsm.GRASP] and releases == [fsm.RELEASE]
  first_release = next(i for i, (state, _) in enumerate(log) if state == fsm.RELEASE)
  assert log[first_release][1].release_weld
  last_grasp = max(i for i, (state, _) in enumerate(log) if state == fsm.GRASP)
  assert log[last_grasp][1].activate_weld


def test_the_gripper_closes_and_opens_along_a_smoothstep():
  machine, physics = _machine()
  log = _run(machine, physics)
  grip = round(machine.params.grip_time / DT)
  closing = [command.gripper_opening for state, command in log if state == fsm.GRASP]
  opening = [command.gripper_opening for state, command in log if state == fsm.RELEASE]
  for k, (close, open_) in enumerate(zip(closing, opening), start=1):
    assert close == pytest.approx(OPEN * (1 - trajectory.smoothstep(k / grip)), abs=1e-15)
    assert open_ == pytest.approx(OPEN * trajectory.smoothstep(k / grip), abs=1e-15)
  assert closing[-1] == 0.0 and opening[-1] == OPEN
  approach = [command.gripper_opening for state, command in log if state == fsm.APPROACH]
  assert set(approach) == {OPEN}  # the fingers start open


def test_motion_targets_are_the_chapter_heights_and_the_measured_grasp_offset():
  machine, physics = _machine()
  params = machine.params
  log = _run(machine, physics)
  ends = {}
  for state, command in log:
    if state in fsm.MOTIONS:
      ends[state] = command.position
  np.testing.assert_allclose(ends[fsm.APPROACH], OBJECT + [0, 0, params.approach_height])
  np.testing.assert_allclose(ends[fsm.DESCEND], OBJECT + [0, 0, params.grasp_height])
  np.testing.assert_allclose(ends[fsm.MOVE], GOAL + [0, 0, params.carry_height])
  # PLACE lowers the object's bottom face onto the goal: the tool keeps its grasp offset.
  np.testing.assert_allclose(ends[fsm.PLACE], GOAL + [0, 0, HALF + params.grasp_height],
                             atol=1e-12)
  np.testing.assert_allclose(physics.object, GOAL + [0, 0, HALF], atol=1e-12)


def test_zero_dwells_are_entered_and_left_in_the_same_step():
  machine, physics = _machine(dwell=0.0)
  log = _run(machine, physics)
  assert machine.visited == list(fsm.STATES)
  assert not any(state.startswith('DWELL') for state, _ in log)


def test_a_zero_length_segment_finishes_at_once_without_a_solve():
  machine, physics = _machine(approach_height=0.0)
  physics.tool = OBJECT.copy()  # already where APPROACH goes
  machine.reset(physics, OPEN)
  state, command = machine.state, machine.step(physics)
  assert state == fsm.APPROACH and machine.state == fsm.DWELL_A
  assert command.segment.travelled and not command.solve


def test_an_object_left_behind_by_the_lift_fails_it():
  machine, physics = _machine()
  physics.follows = False
  _run(machine, physics)
  assert machine.failed and machine.visited[-2:] == [fsm.LIFT, fsm.FAILED]
  assert machine.failure_reason.startswith('not_lifted: the object rose 0.0 mm')


def test_a_friction_grasp_waits_for_both_pads_then_holds_without_a_weld():
  machine, physics = _machine(grasp='friction')
  grip = round(machine.params.grip_time / DT)
  log = []
  while machine.state != fsm.DWELL_C:
    assert not machine.failed and len(log) < 5000
    state = machine.state
    if state == fsm.GRASP and sum(1 for s, _ in log if s == fsm.GRASP) == grip + 5:
      physics.contacts = (True, True)  # the pads reach the faces 5 steps after closing
    command = machine.step(physics)
    physics.apply(command)
    log.append((state, command))
  assert sum(1 for state, _ in log if state == fsm.GRASP) == grip + 6
  assert not any(command.activate_weld or command.release_weld for _, command in log)
  np.testing.assert_allclose(machine.finger_axis, [0.0, 1.0, 0.0])  # a face normal


def test_a_friction_grasp_that_never_holds_times_out_as_grasp_missed():
  machine, physics = _machine(grasp='friction')
  log = _run(machine, physics)
  grip = round(machine.params.grip_time / DT)
  timeout = round(grasp.HOLD_TIMEOUT / DT)
  assert machine.failed
  assert sum(1 for state, _ in log if state == fsm.GRASP) == grip + timeout
  assert machine.failure_reason.startswith('grasp_missed: the fingers do not hold the object')
  assert machine.failure_reason.endswith(f'after {(grip + timeout) * DT:.2f} s')


@pytest.mark.parametrize('change, kind', [
    (lambda physics: setattr(physics, 'between', False), 'dropped'),
    (lambda physics: setattr(physics, 'penetration', 0.0065), 'fingers_in_object'),
])
def test_a_friction_object_lost_while_carried_fails_in_that_state(change, kind):
  machine, physics = _machine(grasp='friction')
  physics.contacts = (True, True)
  for _ in range(5000):
    if machine.state == fsm.MOVE or machine.failed:
      break
    physics.apply(machine.step(physics))
  assert machine.state == fsm.MOVE
  change(physics)
  physics.apply(machine.step(physics))
  assert machine.failed
  assert machine.failure_reason.startswith(f'{kind}: ')
  assert machine.failure_reason.endswith('in MOVE')


@pytest.mark.parametrize('profile', ['trapezoid', 'quintic', 'smoothstep', 'scurve', 'linear'])
def test_every_profile_moves_the_tool_monotonically_to_each_target(profile):
  machine, physics = _machine(profile=profile)
  log = _run(machine, physics)
  assert machine.done
  positions = [command.position for state, command in log if state == fsm.MOVE]
  travelled = [np.linalg.norm(p - positions[0]) for p in positions]
  assert all(b >= a - 1e-12 for a, b in zip(travelled, travelled[1:]))
  carried = GOAL + [0, 0, machine.params.carry_height]
  np.testing.assert_allclose(positions[-1], carried, atol=1e-12)


@pytest.mark.parametrize('speed, steps, ends', [(0.0, 1, plans.DONE), (0.005, 1, plans.DONE),
                                                (0.05, 50, fsm.FAILED)])
def test_a_conditional_wait_ends_when_the_object_rests_or_fails_at_its_time(speed, steps, ends):
  machine = fsm.Machine(fsm.PickPlaceParams(), DT,
                        plans.pick_and_place() + plans.wait(1.0, until='at_rest'))
  physics = KinematicPhysics()
  machine.reset(physics, OPEN)
  physics.speed = speed
  log = _run(machine, physics)
  assert dict(_durations(log))[plans.WAIT] == steps
  assert machine.state == ends
  if ends == fsm.FAILED:
    assert machine.failure_reason.startswith(
        "wait_timeout: wait(seconds=1.0, until='at_rest') did not end within 1 s")
