"""The reward formulas at their edges: each stated number, and each rule just inside and just
outside its threshold (tasks/rewards.py's section heads and the README's Agents section)."""

import math

import numpy as np
import pytest

from cx4_suite.tasks import rewards

TOLERANCE = rewards.Tolerance(xy=0.03, z=0.005)  # m, pick_place's (README)
DESIRED = (0.3, 0.0, 0.0075)  # m, where a 1.5 cm cube's centre rests on its goal
RESTING = rewards.RewardTerms(reach_distance=0.0, closure=0.0, held=False, released=True,
                              object_speed=0.0)
HELD = RESTING._replace(held=True, released=False, closure=1.0)


def _at(dx=0.0, dy=0.0, dz=0.0):
  """Returns a point offset from DESIRED."""
  return (DESIRED[0] + dx, DESIRED[1] + dy, DESIRED[2] + dz)


# The gaussian tolerance of move, track and the scripted pick-and-place

def test_tracking_is_one_up_to_two_millimetres_and_a_tenth_five_centimetres_past():
  assert rewards.tracking(0.0) == 1.0
  assert rewards.tracking(0.002) == 1.0
  assert rewards.tracking(0.00201) < 1.0
  assert rewards.tracking(0.002 + 0.05) == pytest.approx(0.1, rel=1e-12)
  assert rewards.tracking(0.002 + 0.025) == pytest.approx(0.1 ** 0.25, rel=1e-12)


def test_the_scripted_place_reward_is_one_within_success_and_a_tenth_thirty_centimetres_past():
  assert rewards.object_on_goal(0.03, 0.03) == 1.0
  assert rewards.object_on_goal(0.0301, 0.03) < 1.0
  assert rewards.object_on_goal(0.03 + 0.3, 0.03) == pytest.approx(0.1, rel=1e-12)
  assert rewards.object_on_goal(0.01 + 0.3, 0.01) == pytest.approx(0.1, rel=1e-12)


def test_the_gaussian_is_a_tenth_a_margin_past_the_bound_and_its_fourth_root_half_way():
  value = rewards.gaussian_tolerance(0.5, 0.2, 0.6)  # half the margin past the bound
  assert value == pytest.approx(0.1 ** 0.25, rel=1e-12)
  assert rewards.gaussian_tolerance(0.8, 0.2, 0.6) == pytest.approx(0.1, rel=1e-12)


# The one form of an agent's reward

def test_paid_pays_the_shaping_short_of_success_and_one_less_with_termination():
  assert rewards.paid(False, 0.25, False) == 0.25
  assert rewards.paid(False, 0.25, True) == -0.75
  assert rewards.paid(True, 0.25, True) == 0.0
  assert rewards.paid(True, 0.25, False) == 1.0


# reach and hold

def test_reach_shaping_over_its_own_range():
  assert rewards.TARGET_WEIGHT == 0.9
  assert rewards.TARGET_RANGE == 0.5  # m
  assert rewards.reach_shaping('dense', 0.1, shaping_range=0.2) == pytest.approx(0.45)
  assert rewards.reach_shaping('dense', 0.1999, shaping_range=0.2) > 0.0
  assert rewards.reach_shaping('dense', 0.2, shaping_range=0.2) == 0.0
  assert rewards.reach_shaping('dense', 0.3, shaping_range=0.2) == 0.0
  assert rewards.reach_shaping('sparse', 0.0, shaping_range=0.2) == 0.0


def test_hold_shaping_is_one_less_the_error_over_half_a_radian():
  assert rewards.hold_shaping(0.1) == pytest.approx(0.8)
  assert rewards.hold_shaping(0.75) == 0.0


# Where the object rests: placed, at rest, success

def test_offsets_are_the_horizontal_distance_and_the_signed_height():
  d_xy, dz = rewards.offsets(_at(0.03, -0.04, -0.002), DESIRED)
  assert d_xy == pytest.approx(0.05)
  assert dz == pytest.approx(-0.002)
  d_xy, dz = rewards.offsets((0.3, 0.5, 0.1), (0.0, 0.1, 0.0))  # a goal off the x axis
  assert d_xy == pytest.approx(0.5)
  assert dz == pytest.approx(0.1)


def test_placed_at_exactly_the_tolerance():
  origin = (0.0, 0.0, 0.0)
  assert rewards.placed((0.03, 0.0, 0.005), origin, TOLERANCE) is True
  assert rewards.placed((0.0, -0.03, -0.005), origin, TOLERANCE) is True


@pytest.mark.parametrize('offset, placed', [
    (dict(dx=0.0299), True), (dict(dx=0.0301), False),
    (dict(dy=-0.0299), True), (dict(dy=-0.0301), False),
    (dict(dx=0.0212, dy=0.0212), True), (dict(dx=0.0213, dy=0.0213), False),
    (dict(dz=0.0049), True), (dict(dz=0.0051), False),
    (dict(dz=-0.0049), True), (dict(dz=-0.0051), False),
])
def test_placed_within_three_centimetres_across_and_five_millimetres_up_or_down(offset, placed):
  assert rewards.placed(_at(**offset), DESIRED, TOLERANCE) is placed


def test_success_needs_the_object_released_slower_than_a_centimetre_a_second_and_no_collision():
  assert rewards.REST_SPEED == 0.01  # m/s
  assert rewards.success(DESIRED, DESIRED, RESTING._replace(object_speed=0.0099), TOLERANCE)
  assert not rewards.success(DESIRED, DESIRED, RESTING._replace(object_speed=0.01), TOLERANCE)
  assert not rewards.success(DESIRED, DESIRED, RESTING._replace(released=False), TOLERANCE)
  assert not rewards.success(DESIRED, DESIRED, RESTING._replace(collided=True), TOLERANCE)
  assert not rewards.success(_at(dx=0.031), DESIRED, RESTING, TOLERANCE)
  assert rewards.placed_at_rest(DESIRED, DESIRED, True, 0.0099, TOLERANCE) is True
  assert rewards.placed_at_rest(DESIRED, DESIRED, True, 0.0101, TOLERANCE) is False
  assert rewards.placed_at_rest(DESIRED, DESIRED, False, 0.0, TOLERANCE) is False
  assert rewards.placed_at_rest(_at(dz=0.006), DESIRED, True, 0.0, TOLERANCE) is False


# The staged dense reward

def test_the_transport_stage_counts_the_climb_to_fifteen_centimetres_across_and_down():
  assert rewards.CLEARANCE == 0.15  # m
  assert rewards.NEAR_GOAL == 0.05  # m
  assert rewards.TRANSPORT_SCALE == 0.3  # m
  # 10 cm across, 5 cm up: 10 cm still to climb (twice: up and down again), 10 across, 5 down.
  assert rewards.transport(_at(dy=0.1, dz=0.05), DESIRED) == pytest.approx(
      1 - math.tanh((0.1 + 0.05 + 2 * 0.1) / 0.3))
  # 2.5 cm across, near the goal: the climb counts half.
  assert rewards.transport(_at(dx=0.025, dz=0.05), DESIRED) == pytest.approx(
      1 - math.tanh((0.025 + 0.05 + 2 * 0.1 * 0.5) / 0.3))
  # Above the clearance: nothing to climb, only the way across and down.
  assert rewards.transport(_at(dy=0.1, dz=0.2), DESIRED) == pytest.approx(
      1 - math.tanh((0.1 + 0.2) / 0.3))
  # Below the resting height (pushed into the floor, or a goal above): the height counts up.
  assert rewards.transport(_at(dz=-0.01), DESIRED) == pytest.approx(1 - math.tanh(0.01 / 0.3))
  assert rewards.transport(DESIRED, DESIRED) == 1.0


def test_dense_reaching_and_closing_the_fingers():
  assert (rewards.REACH_WEIGHT, rewards.GRIP_WEIGHT, rewards.REACH_SCALE) == (0.3, 0.1, 10.0)
  far = _at(dy=0.3)
  terms = RESTING._replace(released=False, reach_distance=0.1, closure=0.5)
  assert rewards.dense(far, DESIRED, terms, TOLERANCE) == pytest.approx(
      0.3 * (1 - math.tanh(1.0)) + 0.1 * 0.5)
  assert rewards.dense(far, DESIRED, terms._replace(reach_distance=0.0, closure=1.0),
                       TOLERANCE) == pytest.approx(0.4)


def test_dense_once_held_or_placed_is_four_tenths_plus_half_the_transport():
  assert rewards.HOLD_BASE == pytest.approx(0.4)
  assert rewards.TRANSPORT_WEIGHT == 0.5
  above = _at(dy=0.1, dz=0.05)
  expected = 0.4 + 0.5 * rewards.transport(above, DESIRED)
  assert rewards.dense(above, DESIRED, HELD, TOLERANCE) == pytest.approx(expected)
  # Placed but still touched by a pad (not released): held's stage, not reaching's.
  touched = RESTING._replace(released=False, reach_distance=0.5)
  near = _at(dx=0.02)
  assert rewards.dense(near, DESIRED, touched, TOLERANCE) == pytest.approx(
      0.4 + 0.5 * rewards.transport(near, DESIRED))
  # Just off the goal and not held: reaching's stage.
  off = _at(dx=0.031)
  assert rewards.dense(off, DESIRED, touched, TOLERANCE) == pytest.approx(
      0.3 * (1 - math.tanh(5.0)))


def test_dense_and_sparse_pay_one_on_success_only():
  assert rewards.dense(DESIRED, DESIRED, RESTING, TOLERANCE) == 1.0
  assert rewards.sparse(DESIRED, DESIRED, RESTING, TOLERANCE) == 1.0
  moving = RESTING._replace(object_speed=0.02)
  assert rewards.dense(DESIRED, DESIRED, moving, TOLERANCE) == pytest.approx(0.9)
  assert rewards.sparse(DESIRED, DESIRED, moving, TOLERANCE) == 0.0
  assert rewards.FUNCTIONS == {'dense': rewards.dense, 'sparse': rewards.sparse}
  assert rewards.REWARDS == ('dense', 'sparse')


def test_batch_takes_each_rows_own_terms():
  achieved = np.array([DESIRED, DESIRED])
  terms = [RESTING, RESTING._replace(released=False)]
  paid = rewards.batch(rewards.sparse, achieved, achieved, terms, TOLERANCE, False)
  assert isinstance(paid, np.ndarray) and paid.shape == (2,)
  np.testing.assert_array_equal(paid, [1.0, 0.0])
  one = rewards.batch(rewards.dense, np.array(DESIRED), list(DESIRED), HELD, TOLERANCE, True)
  assert isinstance(one, float) and one == pytest.approx(0.9 - 1.0)
  assert rewards.paid_by(rewards.sparse, DESIRED, DESIRED, RESTING, TOLERANCE, True) == 0.0
  assert rewards.paid_by(rewards.sparse, DESIRED, DESIRED, RESTING, TOLERANCE, False) == 1.0


@pytest.mark.parametrize('achieved, speed, pays', [
    ((0.03, 0.0, 0.0), 0.0, True),  # exactly 3 cm across
    ((0.0, 0.0, 0.005), 0.0, True),  # exactly 5 mm up
    ((0.0, 0.0, -0.005), 0.0, True),  # exactly 5 mm down
    ((0.0, 0.0, 0.0), np.nextafter(0.01, 0.0), True),  # just slower than 1 cm/s
    ((0.0, 0.0, 0.0), 0.01, False),  # exactly 1 cm/s: not at rest
    ((np.nextafter(0.03, 1.0), 0.0, 0.0), 0.0, False),
])
def test_dense_pays_one_at_exactly_the_tolerance_and_not_at_the_rest_speed(achieved, speed,
                                                                           pays):
  terms = RESTING._replace(object_speed=speed)
  reward = rewards.dense(achieved, (0.0, 0.0, 0.0), terms, rewards.Tolerance(xy=0.03, z=0.005))
  assert (reward == 1.0) is pays
