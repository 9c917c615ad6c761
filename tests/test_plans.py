"""Plans as values: repr, equality, JSON, refusals, and the waypoints the checks walk."""

import json

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import motion
from cx4_suite import plans
from cx4_suite.plans import geometry
from cx4_suite.plans import timing
from kinematic import GOAL, HALF, OBJECT, OPEN  # pylint: disable=wrong-import-order
from kinematic import KinematicPhysics  # pylint: disable=wrong-import-order

PARAMS = fsm.PickPlaceParams()
DT = 0.02
SORT = (plans.pick('red') + plans.place('red', 'bin_a') + plans.retreat(0.08)
        + plans.pick('blue') + plans.place('blue', on='red'))


def test_pick_then_place_are_the_chapters_fourteen_states():
  assert plans.pick_and_place().states == fsm.STATES
  assert len(fsm.STATES) == 14 and fsm.STATES[-1] == plans.DONE


def test_a_plan_is_a_value_with_a_repr_equality_and_a_json_round_trip():
  assert repr(SORT) == ("pick(object='red') + place(object='red', goal='bin_a')"
                        " + retreat(height=0.08) + pick(object='blue')"
                        " + place(object='blue', on='red')")
  assert SORT == (plans.pick('red') + plans.place('red', 'bin_a') + plans.retreat(0.08)
                  + plans.pick('blue') + plans.place('blue', on='red'))
  assert SORT != plans.pick_and_place()
  restored = plans.from_dict(json.loads(json.dumps(SORT.to_dict())))
  assert restored == SORT and hash(restored) == hash(SORT)
  assert SORT.objects() == ('red', 'blue') and SORT.goals() == ('bin_a',)
  assert SORT.placements == (('red', 'bin_a', None), ('blue', None, 'red'))


@pytest.mark.parametrize('build, message', [
    (lambda: plans.place('red') + plans.pick('red'), "places 'red', but the gripper holds None"),
    (lambda: plans.pick('red') + plans.pick('blue'), "picks while 'red' is still held"),
    (lambda: plans.pick('red') + plans.place('blue'), "places 'blue', but the gripper holds 'red'"),
    (lambda: plans.place('red', 'bin', on='blue'), 'a goal or an object'),
    (lambda: plans.place('red', on='red'), "cannot set 'red' on itself"),
    (lambda: plans.pick('two words'), 'pick object must be None or a name'),
    (lambda: plans.wait(-1.0), 'wait seconds'),
    (lambda: plans.retreat(0.0), 'retreat height'),
    (lambda: plans.move_to((0.2, 0.1)), 'move_to position'),
    (lambda: plans.wait(until='at_rest'), 'wait seconds must be above 0 with'),
    (lambda: plans.wait(1.0, until='moving'), "wait until must be one of 'at_rest'"),
    (lambda: plans.wait(1.0, object='red'), 'give until too'),
    (lambda: plans.from_dict([{'primitive': 'jump'}]), "NAME one of move_to, pick, place"),
])
def test_a_plan_that_cannot_run_is_refused_with_the_step_that_cannot(build, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    build()


def test_waypoints_follow_each_object_to_where_it_was_placed():
  where = geometry.Layout({'red': (np.array([0.18, 0.30, 0.0075]), 0.0075),
                        'blue': (np.array([0.15, 0.15, 0.0075]), 0.0075)},
                       {'bin_a': np.array([0.18, 0.0, 0.0])})
  points = geometry.waypoints(SORT, PARAMS, where)
  assert [p.state for p in points] == ['APPROACH', 'DESCEND', 'LIFT', 'MOVE', 'PLACE', 'RETREAT',
                                       'APPROACH', 'DESCEND', 'LIFT', 'MOVE', 'PLACE']
  assert [p.carried for p in points] == [None, None, 'red', 'red', 'red', None, None, None,
                                         'blue', 'blue', 'blue']
  np.testing.assert_allclose(points[4].point, [0.18, 0.0, 0.0075 + PARAMS.grasp_height])
  np.testing.assert_allclose(points[5].point, points[4].point + [0, 0, 0.08])
  # blue goes on red where red was set down: its bottom on red's top face, 15 mm up
  np.testing.assert_allclose(points[9].point, [0.18, 0.0, 0.015 + PARAMS.carry_height])
  np.testing.assert_allclose(points[10].point, [0.18, 0.0, 0.015 + 0.0075 + PARAMS.grasp_height])


def test_planned_steps_count_every_motion_dwell_grip_and_wait():
  plan = plans.pick_and_place() + plans.wait(0.5) + plans.move_to((0.3, 0.1, 0.2))
  where = geometry.Layout({'target_object': (np.array([0.18, 0.30, 0.0075]), 0.0075)},
                       {'goal_position': np.array([0.18, 0.0, 0.0])})
  start = np.array([0.18, 0.15, 0.20])
  points = geometry.waypoints(plan, PARAMS, where)
  motions, previous = 0, start
  for waypoint in points:
    motions += motion.Segment(previous, waypoint.point - previous, PARAMS.profile,
                              PARAMS.limits, DT).n_steps
    previous = waypoint.point
  assert timing.planned_steps(plan, PARAMS, start, points, DT) == motions + 6 * 25 + 2 * 30 + 25


def test_a_layout_answers_the_scene_questions_by_the_physics_names():
  where = geometry.Layout({'target_object': (np.array([0.18, 0.30, 0.0075]), 0.0075),
                        'red': ([0.1, 0.2, 0.01], 0.01)},
                       {'goal_position': np.array([0.18, 0.0, 0.0]), 'bin_a': [0.3, 0.0, 0.0]})
  np.testing.assert_array_equal(where.object_position(), [0.18, 0.30, 0.0075])  # None: default
  np.testing.assert_array_equal(where.object_position('red'), [0.1, 0.2, 0.01])
  assert where.object_half_size() == 0.0075 and where.object_half_size('red') == 0.01
  np.testing.assert_array_equal(where.goal_position(), [0.18, 0.0, 0.0])
  np.testing.assert_array_equal(where.goal_position('bin_a'), [0.3, 0.0, 0.0])
  with pytest.raises(KeyError):
    where.object_position('blue')


def test_the_machine_ends_every_motion_where_the_checked_waypoints_lie():
  # The machine on its kinematic stand-in (the tool lands where commanded), and the
  # waypoints the load-time checks walk through the same scene: one geometry.
  plan = (plans.pick_and_place() + plans.wait(0.1) + plans.move_to((0.25, 0.1, 0.2))
          + plans.retreat(0.05))
  machine = fsm.Machine(PARAMS, DT, plan)
  physics = KinematicPhysics()
  machine.reset(physics, OPEN)
  ends = []
  while not machine.done:
    assert not machine.failed
    state, command = machine.state, machine.step(physics)
    physics.apply(command)
    if state in plans.MOTIONS and machine.state != state:
      ends.append((state, command.position))
  where = geometry.Layout({'target_object': (OBJECT, HALF)}, {'goal_position': GOAL})
  points = geometry.waypoints(plan, PARAMS, where)
  assert [state for state, _ in ends] == [point.state for point in points]
  for (state, end), point in zip(ends, points):
    # The machine's grasp offset is measured (the tool less the object when the grasp
    # closes), the plan's is grasp_height up: they differ by rounding alone here.
    np.testing.assert_allclose(end, point.point, atol=1e-12, err_msg=state)
