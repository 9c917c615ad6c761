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
from cx4_suite.tasks import expert_routes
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
    expert_routes.check_followable(plans.pick_and_place() + plans.move_to((0.2, 0.1, 0.2)))
  assert str(error.value) == (
      "plan step 2 (move_to(position=(0.2, 0.1, 0.2))) cannot be followed by the agents' expert,"
      ' which decides from the observation without a clock and ends with the last placement:'
      " leave it out of a plan with controller='agent'")
  assert error.value.parameter == 'plan' and error.value.value == plans.move_to((0.2, 0.1, 0.2))
  expert_routes.check_followable(plans.pick() + plans.move_to((0.2, 0.1, 0.2)) + plans.place())
  with pytest.raises(errors.InvalidParameterError, match='^plan step 0 .wait'):
    expert_routes.check_followable(plans.wait(0.5) + plans.pick_and_place())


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
  physics = _Physics()
  task.get_observation = lambda observed: observation if observed is physics else None
  expert = experts.PickPlaceExpert(task, physics)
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
  carries, approaches = expert_routes.routes(plan, fsm.PickPlaceParams(), layout, (0.2, 0.3, 0.2))
  lift = (0.2, 0.3, HALF + GRASP + 0.12)
  route = expert_routes.Route
  assert carries[0] == route(((plans.LIFT, lift), (plans.MOVE_TO, (0.25, 0.1, 0.2))),
                             before=(0.2, 0.3, HALF + GRASP))
  assert carries[1] is None and approaches[0] is None
  placed = (0.2, 0.0, HALF + GRASP)
  retreat = (0.2, 0.0, HALF + GRASP + 0.05)
  assert approaches[1] == route(((plans.RETREAT, retreat), (plans.MOVE_TO, (0.3, 0.2, 0.2))),
                                before=placed)
  assert expert_routes.route_target(None, (0.0, 0.0, 0.0)) is None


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
  physics = _Physics()
  task.object_half_sizes = lambda asked: [HALF, 0.01] if asked is physics else None
  expert = experts.PickPlaceExpert(task, physics)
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


class _RecordingSolver:
  """A stand-in IK solver: records each solve and answers joints made from its target."""

  def __init__(self):
    self.solved = []

  def solve(self, *arguments):
    self.solved.append(arguments)
    return type('Result', (), {'joint_positions': np.array([7.0] * 6)})()


class _ServoPhysics:
  """A stand-in physics of two servos whose slowest trails by (10 + 2) / 100 = 0.12 s."""

  class model:  # pylint: disable=invalid-name,too-few-public-methods
    actuator_gainprm = np.array([[100.0], [200.0]])
    actuator_biasprm = np.array([[0.0, -100.0, -10.0], [0.0, -200.0, -4.0]])
    dof_damping = np.array([2.0, 2.0])

  arm_actuator_ids = [0, 1]
  arm_dof_adr = [0, 1]


def _joint_driver(monkeypatch):
  solver = _RecordingSolver()
  physics = _ServoPhysics()
  monkeypatch.setattr(experts.ik, 'arm_solver',
                      lambda given: solver if given is physics else None)
  actions = _RecordingActions()
  actions.mode = 'joint'
  task = type('Task', (), {'actions': actions})()
  return experts._driver(task, physics), solver, actions  # pylint: disable=protected-access


def _joint_observation(velocity=(0.0, 0.0, 0.0)):
  return {'end_effector_position': np.array([0.3, 0.0, 0.2]),
          'end_effector_velocity': np.array(velocity, float),
          'finger_axis': np.array([1.0, 0.0]),
          'joint_positions': np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.004, 0.004])}


def test_the_joint_driver_solves_for_the_lead_target_from_the_observed_joints(monkeypatch):
  """At rest 10 cm from the waypoint the speed wanted is what 1 m/s^2 adds in 0.1 s,
  0.1 m/s; the 0.12 s lag puts the target 12 mm ahead. The fingers' axis turns 0.1 rad
  towards the one asked for, the tool pointing down."""
  driver, solver, actions = _joint_driver(monkeypatch)
  assert driver(_joint_observation(), [0.3, 0.1, 0.2], (0.0, 1.0), 0.004) == 'action'
  (joints, position, tool_axis, finger_axis), = solver.solved
  np.testing.assert_array_equal(joints, [0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
  np.testing.assert_allclose(position, [0.3, 0.012, 0.2], atol=1e-12)
  assert tool_axis == (0.0, 0.0, -1.0)
  np.testing.assert_allclose(finger_axis, (math.cos(0.1), math.sin(0.1), 0.0), atol=1e-12)
  (targets, opening), = actions.asked
  np.testing.assert_array_equal(targets, [7.0] * 6)
  assert opening == 0.004


def test_the_joint_driver_leads_by_the_tools_speed_and_leaves_the_axis_free(monkeypatch):
  """Moving at 0.05 m/s, the speed wanted is 0.05 + 0.1 capped at the 0.1 m/s cruise: still
  12 mm ahead; a waypoint 5 mm off, within the lead, is the target itself. No axis asked for
  leaves the fingers' axis to the solver."""
  driver, solver, actions = _joint_driver(monkeypatch)
  driver(_joint_observation((0.0, 0.05, 0.0)), [0.3, 0.2, 0.2], None, 0.0)
  _, position, _, finger_axis = solver.solved[-1]
  np.testing.assert_allclose(position, [0.3, 0.012, 0.2], atol=1e-12)
  assert finger_axis is None and actions.asked[-1][1] == 0.0
  driver(_joint_observation(), [0.3, 0.0, 0.205], None, 0.0)
  np.testing.assert_allclose(solver.solved[-1][1], [0.3, 0.0, 0.205], atol=1e-12)


def test_an_expert_of_joint_actions_drives_through_ik_of_its_own_physics(monkeypatch):
  solver = _RecordingSolver()

  class Physics(_ServoPhysics, _Physics):
    pass

  physics = Physics()
  monkeypatch.setattr(experts.ik, 'arm_solver',
                      lambda given: solver if given is physics else None)
  task = _Task()
  task.actions = _RecordingActions()
  task.actions.mode = 'joint'
  observation = dict(_at(0.05, 0.2), **_joint_observation())
  task.get_observation = lambda observed: observation if observed is physics else None
  expert = experts.PickPlaceExpert(task, physics)
  assert expert(None) == 'action' and expert.phase == 'approach'
  (joints, _, _, finger_axis), = solver.solved
  np.testing.assert_array_equal(joints, [0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
  assert finger_axis is None  # a weld grasp leaves the fingers' axis free


def test_the_expert_hands_the_driver_its_axis_and_opening():
  """A friction grasp over the cube, the fingers along a face normal: down, fingers open."""
  actions = _RecordingActions()
  task = _Task(grasp='friction')
  task.actions = actions
  reference = np.array([0.3, 0.1, HOVER])
  observation = dict(_at(0.0, HOVER, finger_axis=(0.0, 1.0)), reference_position=reference)
  task.get_observation = lambda physics: observation
  expert = experts.PickPlaceExpert(task, _Physics())
  expert(None)
  assert expert.phase == 'descend'
  position, axis, opening, asked_reference, finger_reference = actions.asked[-1]
  np.testing.assert_allclose(position, experts.reference_step(reference, GRASP_POINT))
  assert axis == (0.0, 1.0) and opening == TRAVEL
  assert asked_reference == reference.tolist() and finger_reference == (0.0, 1.0)


def test_without_a_finger_reference_the_fingers_own_axis_is_turned():
  """Joint actions observe no finger reference: the fingers' axis is read instead."""
  observation = _at(0.0, HOVER)
  del observation['finger_reference']
  observation['finger_axis'] = np.array([0.0, 1.0])
  phase, _, axis, _ = _decide(observation, grasp='friction')
  assert (phase, axis) == ('descend', (0.0, 1.0))  # the face normal along the fingers


def test_the_lead_target_slows_down_to_stop_on_the_waypoint():
  """2 mm from the waypoint, 1 m/s^2 stops a tool from sqrt(2 * 1 * 0.002) = 0.0632 m/s:
  a lag of 0.01 s leads by 0.632 mm, not the cruise's 1 mm."""
  command = experts.lead_target([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.002, 0.0, 0.0], 0.01)
  np.testing.assert_allclose(command, [0.000632455532, 0.0, 0.0], rtol=1e-9)
  command = experts.lead_target([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0], 0.01)
  np.testing.assert_allclose(command, [0.001, 0.0, 0.0], rtol=1e-12)  # cruising


def test_the_reference_step_slows_down_to_stop_on_the_waypoint():
  """5 mm from the waypoint the speed from which 1 m/s^2 stops it is 0.1 m/s: 2 mm a step."""
  np.testing.assert_allclose(experts.reference_step([0.0, 0.0, 0.0], [0.005, 0.0, 0.0]),
                             [0.002, 0.0, 0.0], rtol=1e-12)
  np.testing.assert_allclose(experts.reference_step([0.0, 0.0, 0.0], [0.1, 0.0, 0.0]),
                             [0.003, 0.0, 0.0], rtol=1e-12)  # cruising at 0.15 m/s


def test_the_face_normal_of_a_tilted_cube_is_horizontal_and_of_unit_length():
  """A cube tilted 60 degrees about x and turned 30 about z: the normals are its x and y
  axes' horizontal parts, normalised."""
  tilt = (math.cos(math.pi / 6), math.sin(math.pi / 6), 0.0, 0.0)
  turn = (math.cos(math.pi / 12), 0.0, 0.0, math.sin(math.pi / 12))
  w1, x1, y1, z1 = turn
  w2, x2, y2, z2 = tilt
  quaternion = (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
  y_axis = (-math.sin(math.pi / 6), math.cos(math.pi / 6))  # its y axis, shortened by the tilt
  np.testing.assert_allclose(experts.face_normal(y_axis, quaternion), y_axis, atol=1e-12)
  x_axis = (math.cos(math.pi / 6), math.sin(math.pi / 6))
  np.testing.assert_allclose(experts.face_normal(x_axis, quaternion), x_axis, atol=1e-12)


def _two_point_route():
  """A route from (-1, 0, 0.2) through the move_to positions (0, 0, 0.2), then (0, 1, 0.2):
  the first is reached along x, 1 m long, so passed within 1 cm of the plane x = 0."""
  route = expert_routes.Route
  return route(((plans.MOVE_TO, (0.0, 0.0, 0.2)), (plans.MOVE_TO, (0.0, 1.0, 0.2))),
               before=(-1.0, 0.0, 0.2))


def test_a_move_to_position_is_passed_only_beyond_1_cm_short_of_its_plane():
  route = _two_point_route()
  assert expert_routes.route_target(route, (-0.01, 0.0, 0.2)) == (plans.MOVE_TO, [0.0, 0.0, 0.2])
  assert expert_routes.route_target(route, (-0.01 + EPSILON, 0.0, 0.2)) == (
      plans.MOVE_TO, [0.0, 1.0, 0.2])


def test_a_lift_point_is_passed_once_the_tool_is_within_1_cm_of_its_height():
  route = expert_routes.Route(((plans.LIFT, (0.0, 0.0, 0.2)), (plans.MOVE_TO, (0.3, 0.0, 0.2))),
                              before=(0.0, 0.0, 0.05))
  assert expert_routes.route_target(route, (0.0, 0.0, 0.2 - 0.01)) == (
      plans.MOVE_TO, [0.3, 0.0, 0.2])
  assert expert_routes.route_target(route, (0.0, 0.0, 0.2 - 0.01 - EPSILON)) == (
      plans.LIFT, [0.0, 0.0, 0.2])


# Each threshold at its exact value: the cube at (0, 0) and the goal `to_goal` from it, so
# that the distance off the goal is exactly the one given.

def _exact(to_goal, z, held=True, speed=0.05, **kwargs):
  """An observation of the cube at (0, 0, `z`), the goal `to_goal` (m) from it, the tool
  15 mm over it."""
  observation = _observation((0.0, 0.0, z + GRASP), (0.0, 0.0, z), held=held, speed=speed,
                             **kwargs)
  observation['object_to_goal'] = np.array(to_goal, float)
  return observation


CARRY_LEVEL = -HALF - (CARRY - GRASP)  # m: the goal this far below the cube, it is carried


@pytest.mark.parametrize('to_goal, z, changed, phase', [
    # over the goal at exactly 3 mm: lowered, though not yet below the carry height
    ((0.003, 0.0, CARRY_LEVEL), 0.2, {}, 'lower'),
    # within exactly half the tolerance (15 mm of 3 cm), resting: let go
    ((0.03 / 2, 0.0, -HALF), HALF, {}, 'open'),
    # stalled within exactly nine tenths of the tolerance, resting: let go
    ((0.9 * 0.03, 0.0, -HALF), HALF, {'speed': 0.0}, 'open'),
    # exactly 8 mm off and below the carry height: on its way down
    ((0.008, 0.0, CARRY_LEVEL + 0.005), 0.2, {'tolerance_xy': 0.01}, 'lower'),
    # exactly 2 mm below the carry height (these floats make the sums exact): not yet down
    ((0.008, 0.0, -0.11049999999999999), 0.013, {'tolerance_xy': 0.01}, 'carry'),
    # exactly 1 cm below the carry height: within the slack, carried on
    ((0.1, 0.0, -0.10250000000000001), 0.013000000000000006, {}, 'carry'),
    # exactly 2 mm above and below where it rests: let go
    ((0.0, 0.0, -0.0095), HALF, {}, 'open'),
    ((0.0, 0.0, -0.0055), HALF, {}, 'open'),
])
def test_a_carried_cube_at_a_threshold_exactly_is_judged_inside_it(to_goal, z, changed, phase):
  changed = dict(changed)
  tolerance = {'tolerance_xy': changed.pop('tolerance_xy')} if 'tolerance_xy' in changed else {}
  assert _decide(_exact(to_goal, z, **changed), **tolerance)[0] == phase


def test_the_exact_thresholds_premises_hold():
  """The sums the expert makes of the floats above give the thresholds exactly."""
  clearance = CARRY - GRASP
  assert (0.013 - 0.11049999999999999 + HALF) + clearance - 0.013 == 0.002
  z = 0.013000000000000006
  assert (z - 0.10250000000000001 + HALF) + clearance - z == 0.01
  assert HALF - ((HALF - 0.0095) + HALF) == 0.002
  assert HALF - ((HALF - 0.0055) + HALF) == -0.002


def test_a_friction_grasp_exactly_8_mm_off_the_goal_is_not_squeezed_further():
  """On the floor, squeezing and settled, the grasp keeps closing only farther than 8 mm
  from over the goal."""
  squeezing = {'fingers': (0.0, -0.0101), 'contacts': (1.0, 1.0), 'speed': 0.0}
  assert _decide(_exact((0.008, 0.0, 0.05), HALF + 0.001, **squeezing),
                 grasp='friction')[0] == 'lower'
  assert _decide(_exact((0.008 + EPSILON, 0.0, 0.05), HALF + 0.001, **squeezing),
                 grasp='friction')[0] == 'close'


def test_half_a_contact_or_half_a_weld_does_not_hold():
  """Held is both pads' contacts, or the weld, over one half."""
  for contacts in ((0.5, 1.0), (1.0, 0.5)):
    assert _decide(_carried(0.1, contacts=contacts), grasp='friction')[0] != 'carry'
  half_weld = _carried(0.1)
  half_weld['weld_active'][:] = 0.5
  assert _decide(half_weld)[0] != 'carry'


def test_over_the_cube_is_judged_at_exactly_3_and_8_mm():
  cube = (0.0, 0.1, HALF)
  hover = HALF + APPROACH
  assert _decide(_observation((0.003, 0.1, hover), cube))[0] == 'descend'
  assert _decide(_observation((0.008, 0.1, hover - 0.02), cube))[0] == 'descend'


def test_fingers_exactly_3_hundredths_of_a_radian_off_a_face_are_turned():
  axis = (math.cos(0.03), math.sin(0.03))
  assert abs(experts.turn_between(axis, (1.0, 0.0))) == 0.03  # exactly, for this float
  assert _decide(_at(0.0, HOVER, finger_axis=axis), grasp='friction')[0] == 'descend'


def _second_placement():
  """An expert of a two-cube plan whose second approach leaves the first goal up, then
  through a move_to position, with the first cube placed."""
  task = _Task()
  task.plan = (plans.pick() + plans.place() + plans.retreat(0.05)
               + plans.move_to((0.3, 0.2, 0.2)) + plans.pick('red') + plans.place('red', 'bin'))
  task.start_layout = geometry.Layout({'target_object': ([0.2, 0.3, HALF], HALF),
                                    'red': ([0.3, 0.3, HALF], HALF)},
                                   {'goal_position': [0.2, 0.0, 0.0], 'bin': [0.3, 0.0, 0.0]})
  task.start_tool = (0.2, 0.3, 0.2)
  task.object_half_sizes = lambda physics: [HALF, HALF]
  return experts.PickPlaceExpert(task, _Physics())


def test_an_approach_through_a_move_to_rises_as_the_plan_retreats_then_passes_it():
  expert = _second_placement()
  red = (0.3, 0.3, HALF)
  low = _observation((0.2, 0.0, HALF + GRASP), red)
  low['objects_placed'] = np.array([1.0, 0.0])
  phase, waypoint, axis, opening = expert.decide(low)
  assert (phase, axis, opening) == ('retreat', None, TRAVEL)
  np.testing.assert_allclose(waypoint, [0.2, 0.0, HALF + GRASP + 0.05])
  high = _observation((0.2, 0.0, HALF + GRASP + 0.05), red)
  high['objects_placed'] = np.array([1.0, 0.0])
  phase, waypoint, axis, opening = expert.decide(high)
  assert (phase, axis, opening) == ('approach', None, TRAVEL)
  np.testing.assert_allclose(waypoint, [0.3, 0.2, 0.2])
  beyond = _observation((0.3, 0.2, 0.2), red)
  beyond['objects_placed'] = np.array([1.0, 0.0])
  phase, waypoint, _, _ = expert.decide(beyond)
  assert phase == 'approach'  # the route passed: over the red cube
  np.testing.assert_allclose(waypoint, [0.3, 0.3, HALF + APPROACH])


def test_a_plan_that_starts_with_a_move_to_has_an_approach_route_from_the_start():
  layout = geometry.Layout({'target_object': ([0.2, 0.3, HALF], HALF)},
                        {'goal_position': [0.2, 0.0, 0.0]})
  _, approaches = expert_routes.routes(plans.move_to((0.25, 0.05, 0.2)) + plans.pick_and_place(),
                                       fsm.PickPlaceParams(), layout, (0.3, 0.0, 0.2))
  assert approaches[0] == expert_routes.Route(
      ((plans.MOVE_TO, (0.25, 0.05, 0.2)),), before=(0.3, 0.0, 0.2))
