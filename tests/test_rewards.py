"""The reward formulas, as functions of plain floats: each task's shape, bounds and tolerance."""

import numpy as np
import pytest
from dm_control.utils import rewards as dm_rewards

from cx4_suite.tasks import rewards


def test_scalar_tolerance_equals_dm_control_rewards_tolerance():
  for x in np.concatenate([np.linspace(0, 1, 201), [0.03, 0.0300001, 5.0]]):
    expected = dm_rewards.tolerance(x, bounds=(0.0, 0.03), margin=0.3, sigmoid='gaussian')
    assert rewards.gaussian_tolerance(float(x), 0.03, 0.3) == pytest.approx(
        float(expected), rel=1e-12, abs=1e-300)


def test_tracking_pays_one_within_its_tolerance_and_the_margin_value_past_it():
  assert rewards.tracking(rewards.TRACKING_TOLERANCE) == 1.0
  past = rewards.TRACKING_TOLERANCE + rewards.TRACKING_MARGIN
  assert rewards.tracking(past) == pytest.approx(rewards.VALUE_AT_MARGIN, rel=1e-12)
  assert rewards.object_on_goal(0.03 + rewards.PLACE_MARGIN, 0.03) == pytest.approx(
      rewards.VALUE_AT_MARGIN, rel=1e-12)


@pytest.mark.parametrize('shaping', [0.0, 0.3, 0.9, 0.999])
def test_paid_is_one_on_success_the_shaping_short_of_it_and_one_less_with_termination(shaping):
  assert rewards.paid(True, shaping, False) == 1.0
  assert rewards.paid(False, shaping, False) == shaping
  assert rewards.paid(True, shaping, True) == 0.0
  assert rewards.paid(False, shaping, True) == shaping - 1.0 < 0.0


def test_reach_shaping_is_linear_from_nine_tenths_at_the_target_to_zero_at_half_a_metre():
  """README: 0.9 (1 - d / 0.5 m), 0 beyond; informative at every distance a target starts
  from (5-30 cm), not flat as tanh(10 d) was there."""
  assert rewards.reach_shaping('dense', 0.0) == pytest.approx(0.9)
  assert rewards.reach_shaping('dense', 0.25) == pytest.approx(0.45)
  assert rewards.reach_shaping('dense', 0.3) == pytest.approx(0.36)
  assert rewards.reach_shaping('dense', 0.4999) > 0.0
  assert rewards.reach_shaping('dense', 0.5) == 0.0
  assert rewards.reach_shaping('dense', 2.0) == 0.0
  starts = np.linspace(0.05, 0.30, 26)
  slopes = np.diff([rewards.reach_shaping('dense', float(d)) for d in starts]) / np.diff(starts)
  np.testing.assert_allclose(slopes, -1.8)
  assert all(rewards.reach_shaping('sparse', float(d)) == 0.0 for d in (0.0, 0.1, 1.0))


def test_hold_shaping_falls_from_one_to_zero_over_half_a_radian():
  assert rewards.hold_shaping(0.0) == 1.0
  assert rewards.hold_shaping(0.25) == pytest.approx(0.5)
  assert rewards.hold_shaping(0.4999) > 0.0
  assert rewards.hold_shaping(0.5) == 0.0
  assert rewards.hold_shaping(2.0) == 0.0


def test_pick_and_place_dense_rewards_lie_below_one_short_of_success():
  tolerance = rewards.Tolerance(xy=0.03, z=0.005)
  desired = [0.3, 0.0, 0.0075]
  held = rewards.RewardTerms(reach_distance=0.0, closure=1.0, held=True, released=False,
                             object_speed=0.0)
  unheld = held._replace(held=False, closure=0.5, reach_distance=0.05)
  far = [0.0, 0.3, 0.0075]
  assert rewards.dense(far, desired, unheld, tolerance) < rewards.HOLD_BASE
  assert rewards.HOLD_BASE <= rewards.dense(far, desired, held, tolerance) < 1.0
  resting = held._replace(held=False, released=True)
  assert rewards.dense(desired, desired, resting, tolerance) == 1.0
  assert rewards.sparse(desired, desired, resting._replace(collided=True), tolerance) == 0.0
  # Short of success the staged reward tops out at 0.4 + 0.5 = 0.9 (README): a cost of at
  # least 0.1 a step with termination.
  assert rewards.HOLD_BASE + rewards.TRANSPORT_WEIGHT == pytest.approx(0.9)
  assert rewards.dense(desired, desired, held, tolerance) == pytest.approx(0.9)


def test_batch_pays_each_row_as_the_step_would():
  tolerance = rewards.Tolerance(xy=0.03, z=0.005)
  desired = [0.3, 0.0, 0.0075]
  resting = rewards.RewardTerms(reach_distance=0.0, closure=0.0, held=False, released=True,
                                object_speed=0.0)
  achieved = np.array([desired, [0.3, 0.031, 0.0075], [0.3, 0.029, 0.0075]])
  for ends in (False, True):
    batch = rewards.batch(rewards.sparse, achieved, [desired] * 3, [resting] * 3, tolerance, ends)
    np.testing.assert_array_equal(batch, np.array([1.0, 0.0, 1.0]) - float(ends))
    assert rewards.batch(rewards.dense, achieved[1], desired, resting, tolerance, ends) == (
        rewards.paid_by(rewards.dense, achieved[1].tolist(), desired, resting, tolerance, ends))
