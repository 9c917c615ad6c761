"""The pick-and-place expert's decisions at their thresholds, on observations made by hand:
each phase chosen just inside each of its conditions and not just outside, with the
waypoint and the finger opening it asks for. A stand-in task answers what the expert reads
of it (the plan's heights, the task's tolerance, the fingers' travel)."""

import math

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.plans import geometry
from cx4_suite.tasks import experts
from cx4_suite.tasks import rewards

HALF = 0.0075  # m, the cube's half-size
TRAVEL = 0.012  # m, the fingers' full opening
APPROACH, GRASP, CARRY = 0.055, 0.015, 0.12  # m, the chapter's heights
GOAL = (0.2, 0.0, 0.0)  # m, the goal site
RESTING_Z = HALF  # m, the cube's centre resting on the goal
CARRIED_Z = RESTING_Z + CARRY - GRASP  # m, the cube's centre at the carry height
EPSILON = 1e-6  # m: just outside a threshold
INSIDE = 1e-9  # m: just inside one (the observation's sums round by a few 1e-18 m)


class _Actions:
  mode = 'ee_delta'
  travel = TRAVEL


class _Task:
  """What the expert reads of its task."""

  def __init__(self, grasp='weld', tolerance_xy=0.03):
    self.params = fsm.PickPlaceParams(grasp=grasp)
    self.actions = _Actions()
    self.tolerance = rewards.Tolerance(tolerance_xy, 0.005)
    self.plan = plans.pick_and_place()


class _Physics:
  def object_half_size(self):
    return HALF


def _expert(**task):
  return experts.PickPlaceExpert(_Task(**task), _Physics())


def _observation(tool, obj, held=False, opening=TRAVEL, speed=0.0, fingers=(0.0, 0.0),
                 contacts=(0.0, 0.0), orientation=(1.0, 0.0, 0.0, 0.0), finger_axis=(1.0, 0.0)):
  """An observation of the tool point and the cube (m), the tool's speed (m/s, along x) and
  the fingers' speeds (m/s)."""
  return {'end_effector_position': np.array(tool, float),
          'object_position': np.array(obj, float),
          'object_to_goal': np.array(GOAL) - np.array(obj, float),
          'finger_opening': np.array([opening]),
          'joint_velocities': np.array([0.0] * 6 + list(fingers)),
          'end_effector_velocity': np.array([speed, 0.0, 0.0]),
          'weld_active': np.array([1.0 if held else 0.0]),
          'finger_contacts': np.array(contacts, float),
          'object_orientation': np.array(orientation, float),
          'finger_reference': np.array(finger_axis, float)}


def _decide(observation, **task):
  return _expert(**task).decide(observation)


def _carried(dx, dz=0.0, speed=0.05, **kwargs):
  """An observation of the cube held `dx` m from over the goal and `dz` m above its carry
  height, the tool 15 mm over its centre and moving at `speed` (m/s)."""
  obj = (GOAL[0] + dx, GOAL[1], CARRIED_Z + dz)
  return _observation((obj[0], obj[1], obj[2] + GRASP), obj, held=True, speed=speed, **kwargs)


def _lowered(dx, dz, speed=0.05, **kwargs):
  """The cube held `dx` m from over the goal, `dz` m above where it rests."""
  obj = (GOAL[0] + dx, GOAL[1], RESTING_Z + dz)
  return _observation((obj[0], obj[1], obj[2] + GRASP), obj, held=True, speed=speed, **kwargs)


# Carrying: lift, carry, lower, open

def test_a_held_cube_below_the_carry_height_is_lifted_straight_up():
  phase, waypoint, axis, opening = _decide(_carried(0.1, dz=-0.01 - EPSILON))
  assert (phase, axis, opening) == ('lift', None, 0.0)
  np.testing.assert_allclose(waypoint, [0.3, 0.0, CARRIED_Z + GRASP], atol=1e-12)
  assert _decide(_carried(0.1, dz=-0.01))[0] == 'carry'  # within the slack: carry on


def test_a_held_cube_at_the_carry_height_is_carried_over_the_goal():
  phase, waypoint, _, opening = _decide(_carried(0.1, dz=0.004))
  assert (phase, opening) == ('carry', 0.0)
  np.testing.assert_allclose(waypoint, [0.2, 0.0, CARRIED_Z + GRASP], atol=1e-12)


def test_a_cube_over_the_goal_is_lowered_onto_where_it_rests():
  phase, waypoint, _, opening = _decide(_carried(0.003 - INSIDE))
  assert (phase, opening) == ('lower', 0.0)
  np.testing.assert_allclose(waypoint, [0.2, 0.0, RESTING_Z + GRASP], atol=1e-8)
  assert _decide(_carried(0.003 + EPSILON))[0] == 'carry'  # not over it, not on its way down


@pytest.mark.parametrize('tolerance_xy, near', [(0.03, 0.015), (0.01, 0.008), (0.004, 0.008)])
def test_a_cube_near_the_goal_goes_on_down_once_below_the_carry_height(tolerance_xy, near):
  """Near is half the tolerance (15 mm of 3 cm), and at least STILL_ALIGNED (8 mm); on its
  way down is 2 mm below the carry height."""
  near -= INSIDE
  assert _decide(_carried(near, dz=-0.002 - EPSILON), tolerance_xy=tolerance_xy)[0] == 'lower'
  assert _decide(_carried(near, dz=-0.002 + INSIDE), tolerance_xy=tolerance_xy)[0] == 'carry'
  assert _decide(_carried(near + INSIDE + EPSILON, dz=-0.005),
                 tolerance_xy=tolerance_xy)[0] == 'carry'


@pytest.mark.parametrize('tolerance_xy, place_xy', [(0.03, 0.015), (0.004, 0.004)])
def test_a_lowered_cube_near_the_goal_and_its_height_is_let_go(tolerance_xy, place_xy):
  """Within half the tolerance, at least PLACED_XY (4 mm), and within 2 mm of its height."""
  inside = place_xy - 1e-9  # a hair inside: the sums' rounding is a few 1e-18 m
  for dz in (0.002 - 1e-9, -0.002 + 1e-9):
    phase, waypoint, _, opening = _decide(_lowered(inside, dz), tolerance_xy=tolerance_xy)
    assert (phase, opening) == ('open', TRAVEL)
    np.testing.assert_allclose(waypoint, [0.2 + inside, 0.0, RESTING_Z + dz + GRASP])
  assert _decide(_lowered(inside, 0.002 + EPSILON), tolerance_xy=tolerance_xy)[0] == 'lower'
  assert _decide(_lowered(inside, -0.002 - EPSILON), tolerance_xy=tolerance_xy)[0] == 'lower'
  assert _decide(_lowered(place_xy + EPSILON, 0.0), tolerance_xy=tolerance_xy)[0] != 'open'


def test_a_stalled_cube_is_let_go_within_nine_tenths_of_the_tolerance():
  """A reference the arm cannot follow: a cube slower than 1 cm/s 27 mm off (of 3 cm) is
  near enough."""
  assert experts.STALLED_PLACE == 0.9 and experts.SETTLED_SPEED == 0.01
  assert _decide(_lowered(0.027, 0.0, speed=0.0099))[0] == 'open'
  assert _decide(_lowered(0.027, 0.0, speed=0.01))[0] != 'open'
  assert _decide(_lowered(0.027 + EPSILON, 0.0, speed=0.0))[0] != 'open'
  # and stalled near the goal at the carry height, it goes on down
  assert _decide(_carried(0.02, dz=0.0, speed=0.0))[0] == 'lower'
  assert _decide(_carried(0.02, dz=0.0, speed=0.01))[0] == 'carry'


def test_a_friction_grasp_still_squeezing_on_the_floor_keeps_closing():
  obj = (0.3, 0.1, HALF + 0.003)
  squeezing = _observation((0.3, 0.1, obj[2] + GRASP), obj, opening=0.008,
                           fingers=(0.0, -0.0101), contacts=(1.0, 1.0))
  phase, waypoint, axis, opening = _decide(squeezing, grasp='friction')
  assert (phase, axis) == ('close', None) and opening == pytest.approx(0.006)
  np.testing.assert_allclose(waypoint, [0.3, 0.1, obj[2] + GRASP])
  for changed in ({'fingers': (0.0, -0.01)}, {'speed': 0.01}):
    observation = _observation((0.3, 0.1, obj[2] + GRASP), obj, opening=0.008,
                               **{'fingers': (0.0, -0.0101), 'contacts': (1.0, 1.0), **changed})
    assert _decide(observation, grasp='friction')[0] != 'close', changed
  lifted = (0.3, 0.1, HALF + 0.003 + EPSILON)
  assert _decide(_observation((0.3, 0.1, lifted[2] + GRASP), lifted, opening=0.008,
                              fingers=(0.0, -0.0101), contacts=(1.0, 1.0)),
                 grasp='friction')[0] == 'lift'


def test_a_friction_grasp_holds_by_both_pads_not_by_a_weld():
  both = _carried(0.1, contacts=(1.0, 1.0))
  both['weld_active'][:] = 0.0
  assert _decide(both, grasp='friction')[0] == 'carry'
  one = _carried(0.1, contacts=(1.0, 0.0), speed=0.0)
  assert _decide(one, grasp='friction')[0] == 'close'  # one pad and a weld: not held yet


def test_a_placed_cube_let_go_is_left_straight_up():
  obj = (0.2, 0.0, RESTING_Z)
  phase, waypoint, _, opening = _decide(_observation((0.2, 0.0, RESTING_Z + GRASP), obj))
  assert (phase, opening) == ('retreat', TRAVEL)
  np.testing.assert_allclose(waypoint, [0.2, 0.0, RESTING_Z + APPROACH])


# Picking: approach, descend, close, reopen

OBJECT = (0.3, 0.1, HALF)
HOVER = HALF + APPROACH
GRASP_POINT = [0.3, 0.1, HALF + GRASP]


def _at(dx, z, **kwargs):
  return _observation((OBJECT[0] + dx, OBJECT[1], z), OBJECT, **kwargs)


def test_the_tool_goes_over_the_cube_first():
  phase, waypoint, axis, opening = _decide(_at(0.05, 0.2))
  assert (phase, axis, opening) == ('approach', None, TRAVEL)
  np.testing.assert_allclose(waypoint, [0.3, 0.1, HOVER])


def test_over_the_cube_is_3_mm_at_the_hover_and_8_mm_on_the_way_down():
  assert _decide(_at(0.003 - INSIDE, HOVER))[0] == 'descend'
  assert _decide(_at(0.003 + EPSILON, HOVER))[0] == 'approach'
  lowered = HOVER - 0.01 - EPSILON
  assert _decide(_at(0.008 - INSIDE, lowered))[0] == 'descend'
  phase, waypoint, _, _ = _decide(_at(0.008 + EPSILON, lowered))
  assert phase == 'approach'  # off to the side on the way down: up first
  np.testing.assert_allclose(waypoint, [0.3 + 0.008 + EPSILON, 0.1, HOVER])
  assert _decide(_at(0.008 - INSIDE, HOVER - 0.01))[0] == 'approach'  # not yet on the way down


def test_descending_heads_for_the_grasp_point_with_the_fingers_open():
  phase, waypoint, _, opening = _decide(_at(0.0, HOVER))
  assert (phase, opening) == ('descend', TRAVEL)
  np.testing.assert_allclose(waypoint, GRASP_POINT)


def test_the_fingers_close_once_settled_at_the_grasp_point():
  z = GRASP_POINT[2]
  phase, waypoint, _, opening = _decide(_at(0.0, z + 0.004, speed=0.0099))
  assert (phase, opening) == ('close', 0.0)  # the weld grasp closes at once
  np.testing.assert_allclose(waypoint, GRASP_POINT)
  assert _decide(_at(0.0, z + 0.004 + EPSILON, speed=0.0))[0] == 'descend'
  assert _decide(_at(0.0, z, speed=0.01))[0] == 'descend'  # not settled yet


def test_closing_goes_on_within_8_mm_once_the_fingers_have_begun():
  z = GRASP_POINT[2]
  closing = 0.9 * TRAVEL - EPSILON
  assert _decide(_at(0.0, z + 0.008, opening=closing, speed=0.05))[0] == 'close'
  assert _decide(_at(0.0, z + 0.008 + EPSILON, opening=closing, speed=0.05))[0] == 'reopen'
  assert _decide(_at(0.0, z + 0.008, opening=0.9 * TRAVEL, speed=0.05))[0] == 'descend'


def test_a_friction_grasp_closes_2_mm_inside_the_opening():
  z = GRASP_POINT[2]
  phase, _, axis, opening = _decide(_at(0.0, z, opening=0.01), grasp='friction')
  assert phase == 'close' and opening == pytest.approx(0.008)
  np.testing.assert_allclose(axis, (1.0, 0.0))  # the face normal nearest the fingers
  assert _decide(_at(0.0, z, opening=0.001), grasp='friction')[2] is not None
  phase, _, _, opening = _decide(_at(0.0, z, opening=0.0015), grasp='friction')
  assert phase == 'close' and opening == 0.0  # never below closed


def test_fingers_closed_on_nothing_reopen():
  z = GRASP_POINT[2]
  phase, waypoint, _, opening = _decide(_at(0.0, z, opening=0.1 * TRAVEL - EPSILON))
  assert (phase, opening) == ('reopen', TRAVEL)
  np.testing.assert_allclose(waypoint, GRASP_POINT)
  assert _decide(_at(0.0, z, opening=0.1 * TRAVEL))[0] == 'close'
  # over the cube, half closed, away from the grasp point: open again where it is
  phase, waypoint, _, opening = _decide(_at(0.0, HOVER, opening=0.5 * TRAVEL))
  assert (phase, opening) == ('reopen', TRAVEL)
  np.testing.assert_allclose(waypoint, [0.3, 0.1, HOVER])


def test_a_friction_grasp_turns_the_fingers_onto_the_faces_before_descending():
  """Within 0.03 rad of a face normal the fingers are turned; farther, the tool waits at the
  hover while they turn."""
  assert experts.TURN_ALIGNED == 0.03  # rad
  for angle, phase in ((0.03 - EPSILON, 'descend'), (0.03 + EPSILON, 'approach')):
    axis = (math.cos(angle), math.sin(angle))
    decided, _, target, _ = _decide(_at(0.0, HOVER, finger_axis=axis), grasp='friction')
    assert decided == phase
    np.testing.assert_allclose(target, (1.0, 0.0), atol=1e-12)


# The rest of the expert

def test_the_servo_lag_is_the_slowest_joints_and_at_least_min_lag():
  class Model:  # pylint: disable=too-few-public-methods
    actuator_gainprm = np.array([[100.0], [200.0]])
    actuator_biasprm = np.array([[0.0, -100.0, -10.0], [0.0, -200.0, -4.0]])
    dof_damping = np.array([2.0, 2.0])

  class Physics:  # pylint: disable=too-few-public-methods
    model = Model()
    arm_actuator_ids = [0, 1]
    arm_dof_adr = [0, 1]

  assert experts.servo_lag(Physics()) == pytest.approx(0.12)  # (10 + 2) / 100
  Model.actuator_biasprm = np.array([[0.0, -100.0, -1.0], [0.0, -200.0, -1.0]])
  assert experts.servo_lag(Physics()) == experts.MIN_LAG == 0.06


def test_the_radial_axis_points_from_the_base_axis():
  x, y = model.BASE_XY
  np.testing.assert_allclose(experts.radial_axis((x - 0.3, y + 0.4, 0.1)), (-0.6, 0.8))


def test_a_plan_the_expert_cannot_follow_is_refused_naming_its_step():
  with pytest.raises(errors.InvalidParameterError) as error:
    experts.check_followable(plans.pick_and_place() + plans.move_to((0.2, 0.1, 0.2)))
  assert str(error.value) == (
      "plan step 2 (move_to(position=(0.2, 0.1, 0.2))) cannot be followed by the agents' expert,"
      ' which decides from the observation without a clock and ends with the last placement:'
      " leave it out of a plan with controller='agent'")
  assert error.value.parameter == 'plan' and error.value.value == plans.move_to((0.2, 0.1, 0.2))
  experts.check_followable(plans.pick() + plans.move_to((0.2, 0.1, 0.2)) + plans.place())
  with pytest.raises(errors.InvalidParameterError, match='^plan step 0 .wait'):
    experts.check_followable(plans.wait(0.5) + plans.pick_and_place())


def test_the_reach_expert_heads_for_the_target():
  expert = experts.ReachExpert.__new__(experts.ReachExpert)
  assert expert.decide({'target_position': np.array([0.1, 0.2, 0.3])}) == (
      'reach', [0.1, 0.2, 0.3], None, 0.0)
  assert experts.ReachExpert.phases == ('reach',)


# What the expert hands on: the driver's arguments, the observation it reads, the routes

class _RecordingActions:
  """Records what a driver asks of the action mode."""
  mode = 'ee_delta'
  travel = TRAVEL

  def __init__(self):
    self.asked = []

  def action_for(self, *arguments):
    self.asked.append(arguments)
    return 'action'


def test_the_delta_driver_steps_the_reference_towards_the_waypoint():
  actions = _RecordingActions()
  task = type('Task', (), {'actions': actions})()
  driver = experts._driver(task, None)  # pylint: disable=protected-access
  observation = {'reference_position': np.array([0.2, 0.1, 0.1]),
                 'finger_reference': np.array([0.0, 1.0])}
  assert driver(observation, [0.3, 0.1, 0.1], (1.0, 0.0), 0.004) == 'action'
  assert actions.asked[-1] == (experts.reference_step([0.2, 0.1, 0.1], [0.3, 0.1, 0.1]),
                               (1.0, 0.0), 0.004, [0.2, 0.1, 0.1], (0.0, 1.0))
  driver(observation, [0.3, 0.1, 0.1], None, 0.0)  # no axis asked for: the radial one
  assert actions.asked[-1][1] == experts.radial_axis([0.3, 0.1, 0.1])


def test_the_expert_reads_the_tasks_observation_and_names_its_phase():
  actions = _RecordingActions()
  task = _Task()
  task.actions = actions
  observation = dict(_at(0.05, 0.2), reference_position=np.array([0.35, 0.1, 0.2]))
  task.get_observation = lambda physics: observation
  expert = experts.PickPlaceExpert(task, _Physics())
  assert expert.phase is None
  assert expert('any time step') == 'action'
  assert expert.phase == 'approach'
  np.testing.assert_allclose(actions.asked[-1][0],
                             experts.reference_step([0.35, 0.1, 0.2], [0.3, 0.1, HOVER]))


def test_the_routes_are_the_plans_points_through_its_move_to_positions():
  plan = (plans.pick() + plans.move_to((0.25, 0.1, 0.2)) + plans.place() + plans.retreat(0.05)
          + plans.move_to((0.3, 0.2, 0.2)) + plans.pick('red') + plans.place('red', 'bin'))
  layout = geometry.Layout({'target_object': ([0.2, 0.3, HALF], HALF),
                         'red': ([0.3, 0.3, HALF], HALF)},
                        {'goal_position': [0.2, 0.0, 0.0], 'bin': [0.3, 0.0, 0.0]})
  carries, approaches = experts.routes(plan, fsm.PickPlaceParams(), layout, (0.2, 0.3, 0.2))
  lift = (0.2, 0.3, HALF + GRASP + 0.12)
  route = experts._Route  # pylint: disable=protected-access
  assert carries[0] == route(((plans.LIFT, lift), (plans.MOVE_TO, (0.25, 0.1, 0.2))),
                             before=(0.2, 0.3, HALF + GRASP))
  assert carries[1] is None and approaches[0] is None
  placed = (0.2, 0.0, HALF + GRASP)
  retreat = (0.2, 0.0, HALF + GRASP + 0.05)
  assert approaches[1] == route(((plans.RETREAT, retreat), (plans.MOVE_TO, (0.3, 0.2, 0.2))),
                                before=placed)
  assert experts.route_target(None, (0.0, 0.0, 0.0)) is None


def test_the_goal_is_judged_across_as_along():
  """The same thresholds off the goal in y as in x, on either side."""
  for sign in (1.0, -1.0):
    obj = (GOAL[0], GOAL[1] + sign * (0.003 - INSIDE), CARRIED_Z)
    phase, waypoint, _, _ = _decide(_observation((obj[0], obj[1], obj[2] + GRASP), obj,
                                                 held=True, speed=0.05))
    assert phase == 'lower'
    np.testing.assert_allclose(waypoint, [0.2, 0.0, RESTING_Z + GRASP], atol=1e-8)
    obj = (GOAL[0], GOAL[1] + sign * 0.1, CARRIED_Z)
    phase, waypoint, _, _ = _decide(_observation((obj[0], obj[1], obj[2] + GRASP), obj,
                                                 held=True, speed=0.05))
    assert phase == 'carry'
    np.testing.assert_allclose(waypoint, [0.2, 0.0, CARRIED_Z + GRASP], atol=1e-12)
  over = _observation((0.3, 0.1 + 0.003 + EPSILON, HOVER), OBJECT)
  assert _decide(over)[0] == 'approach'


def test_either_finger_still_squeezing_keeps_a_friction_grasp_closing():
  obj = (0.3, 0.1, HALF + 0.003)
  squeezing = _observation((0.3, 0.1, obj[2] + GRASP), obj, opening=0.008,
                           fingers=(-0.0101, 0.0), contacts=(1.0, 1.0))
  assert _decide(squeezing, grasp='friction')[0] == 'close'


def test_of_several_placements_the_first_not_done_is_judged_by_its_own_size():
  task = _Task()
  task.object_half_sizes = lambda physics: [HALF, 0.01]
  expert = experts.PickPlaceExpert(task, _Physics())
  resting = _lowered(0.0, 0.0025)  # 10 mm cube resting: its centre 2.5 mm above a 7.5 mm one
  resting['objects_placed'] = np.array([1.0, 0.0])
  assert expert.decide(resting)[0] == 'open'
  resting['objects_placed'] = np.array([0.0, 0.0])
  assert expert.decide(resting)[0] == 'lower'


def test_a_carry_through_a_move_to_rises_then_passes_it():
  task = _Task()
  task.plan = plans.pick() + plans.move_to((0.25, 0.1, 0.2)) + plans.place()
  task.start_layout = geometry.Layout({'target_object': ([0.3, 0.1, HALF], HALF)},
                                   {'goal_position': list(GOAL)})
  task.start_tool = (0.3, 0.1, 0.2)
  expert = experts.PickPlaceExpert(task, _Physics())
  obj = (0.3, 0.1, HALF + 0.001)
  phase, waypoint, _, opening = expert.decide(
      _observation((0.3, 0.1, obj[2] + GRASP), obj, held=True, speed=0.05))
  assert (phase, opening) == ('lift', 0.0)
  np.testing.assert_allclose(waypoint, [0.3, 0.1, HALF + GRASP + 0.12])
  obj = (0.3, 0.1, HALF + 0.12)
  phase, waypoint, _, _ = expert.decide(
      _observation((0.3, 0.1, obj[2] + GRASP), obj, held=True, speed=0.05))
  assert phase == 'carry'
  np.testing.assert_allclose(waypoint, [0.25, 0.1, 0.2])
