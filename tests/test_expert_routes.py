"""The load-time check that the agents' expert can follow a plan's move_to route: the leg
after each route point must keep the tool past it as `route_target` judges it (beyond a
move_to position's plane within 1 cm, as high as a LIFT point within 1 cm), tested on hand-set
layouts just inside and just outside both rules, and on a task that loads or is refused."""

import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import plans
from cx4_suite.plans import geometry
from cx4_suite.tasks import expert_routes
from cx4_suite.tasks import pick_place

HALF = 0.0075  # m
PARAMS = fsm.PickPlaceParams()  # approach 0.055 m, grasp 0.015 m, lift and carry 0.12 m
# How every refusal of a route ends.
ADVICE = (", and the expert, which judges from where the tool is which points it has passed,"
          " would turn back to it: move the move_to positions, or leave them out of a plan with"
          " controller='agent'")


def _layout(object_xy, goal_xy=(0.2, -0.2)):
  return geometry.Layout({'target_object': ([*object_xy, HALF], HALF)},
                         {'goal_position': [*goal_xy, 0.0]})


def test_the_rules_are_a_centimetre():
  assert expert_routes.ROUTE_REACHED == 0.01 and expert_routes.CARRY_SLACK == 0.01


@pytest.mark.parametrize('object_x', [0.291, 0.4])
def test_an_approach_whose_object_lies_within_a_centimetre_behind_the_move_to_is_followed(
    object_x):
  """From (0.2, 0, 0.2) through move_to (0.3, 0, 0.2): the approach point over the object lies
  9 mm back along x, or 10 cm ahead."""
  expert_routes.check_routes(plans.move_to((0.3, 0.0, 0.2)) + plans.pick_and_place(), PARAMS,
                             [_layout((object_x, 0.1))], (0.2, 0.0, 0.2))


def test_an_approach_whose_object_lies_past_a_centimetre_behind_the_move_to_is_refused():
  with pytest.raises(errors.InvalidParameterError) as refused:
    expert_routes.check_routes(plans.move_to((0.3, 0.0, 0.2)) + plans.pick_and_place(), PARAMS,
                               [_layout((0.289, 0.1))], (0.2, 0.0, 0.2))
  assert str(refused.value) == (
      "the agents' expert cannot follow the plan's MOVE_TO point (0.3, 0.0, 0.2): the next"
      ' point, (0.289, 0.1, 0.0625), lies 0.011 m behind its plane (at most 0.01 m)' + ADVICE)
  assert refused.value.parameter == 'plan'


def test_every_layout_is_checked():
  with pytest.raises(errors.InvalidParameterError, match='lies 0.011 m behind'):
    expert_routes.check_routes(plans.move_to((0.3, 0.0, 0.2)) + plans.pick_and_place(), PARAMS,
                               [_layout((0.4, 0.1)), _layout((0.289, 0.1))], (0.2, 0.0, 0.2))


def _carry_over(height):
  """pick() + move_to + place(): the LIFT point is 0.1425 m up over the object at (0.2, 0.2);
  the move_to lies on the way to the goal at (0.2, -0.2), `height` m up."""
  return plans.pick() + plans.move_to((0.2, 0.1, height)) + plans.place()


@pytest.mark.parametrize('height', [0.1335, 0.2])
def test_a_move_to_within_a_centimetre_below_the_lift_is_followed(height):
  expert_routes.check_routes(_carry_over(height), PARAMS, [_layout((0.2, 0.2))], (0.2, 0.2, 0.2))


def test_a_move_to_past_a_centimetre_below_the_lift_is_refused():
  with pytest.raises(errors.InvalidParameterError) as refused:
    expert_routes.check_routes(_carry_over(0.1315), PARAMS, [_layout((0.2, 0.2))], (0.2, 0.2, 0.2))
  assert str(refused.value) == (
      "the agents' expert cannot follow the plan's LIFT point (0.2, 0.2, 0.1425): the next"
      ' point, (0.2, 0.1, 0.1315), lies 0.011 m below it (at most 0.01 m)' + ADVICE)


def _legs(points, end, before=(0.0, 0.0, 0.0)):
  """Checks the legs of a route of `points` ((state, point) pairs) ending at `end` (m)."""
  expert_routes._check_legs(expert_routes.Route(tuple(points), before), end)  # pylint: disable=protected-access


def test_a_lift_point_exactly_a_centimetre_above_the_next_is_followed_a_hair_more_is_not():
  _legs([(plans.LIFT, (0.0, 0.0, 0.01))], (0.3, 0.0, 0.0))  # 0.01 - 0.0 is the 0.01 allowed
  with pytest.raises(errors.InvalidParameterError, match='lies 0.010 m below it'):
    _legs([(plans.LIFT, (0.0, 0.0, 0.01))], (0.3, 0.0, -1e-9))


def test_a_move_to_where_the_tool_already_is_has_no_plane_and_is_followed():
  _legs([(plans.MOVE_TO, (0.1, 0.0, 0.2))], (0.0, 0.0, 0.2), before=(0.1, 0.0, 0.2))


def test_every_leg_of_a_route_of_three_points_is_checked_from_the_point_before_it():
  lift, first, second = ((plans.LIFT, (0.0, 0.0, 0.2)), (plans.MOVE_TO, (0.1, 0.0, 0.2)),
                         (plans.MOVE_TO, (0.1, 0.1, 0.2)))
  _legs([lift, first, second], (0.1, 0.2, 0.2))
  with pytest.raises(errors.InvalidParameterError) as refused:
    _legs([lift, first, second], (0.1, 0.05, 0.2))  # 5 cm back from the last plane, along y
  assert 'MOVE_TO point (0.1, 0.1, 0.2): the next point, (0.1, 0.05, 0.2), lies 0.050 m' in str(
      refused.value)


def test_a_refusal_shows_both_points_to_a_tenth_of_a_millimetre():
  with pytest.raises(errors.InvalidParameterError) as refused:
    _legs([(plans.LIFT, (0.12346, 0.0, 0.15346))], (0.32346, 0.0, 0.12346))
  assert str(refused.value).startswith(
      "the agents' expert cannot follow the plan's LIFT point (0.1235, 0.0, 0.1535): the next"
      ' point, (0.3235, 0.0, 0.1235), lies 0.030 m below it (at most 0.01 m)')


def test_an_agent_task_refuses_a_route_its_expert_would_turn_back_on_and_a_scripted_one_runs_it():
  plan = plans.move_to((0.3, 0.1, 0.2)) + plans.pick_and_place()
  with pytest.raises(errors.InvalidParameterError, match='lies 0.207 m behind its plane'):
    pick_place.plan_task(plan, controller='agent', random=0)
  pick_place.plan_task(plan, random=0)
