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


def test_reach_pays_its_bonus_on_success_and_less_than_its_weight_short_of_it():
  assert rewards.reach('dense', 0.005, 0.01, bonus=7.0) == 8.0
  assert rewards.reach('sparse', 0.005, 0.01) == 1.0
  distances = np.linspace(0.01, 1.0, 50)
  dense = [rewards.reach('dense', float(d), 0.01) for d in distances]
  assert all(0.0 < value < rewards.TARGET_WEIGHT for value in dense)
  assert np.all(np.diff(dense) < 0)
  assert all(rewards.reach('sparse', float(d), 0.01) == 0.0 for d in distances)


def test_hold_falls_from_one_to_zero_over_its_error_scale():
  assert rewards.hold(0.009, 0.01) == 1.0
  assert rewards.hold(0.25, 0.01) == pytest.approx(0.5)
  assert rewards.hold(rewards.POSE_ERROR_SCALE, 0.01) == 0.0
  assert rewards.hold(2.0, 0.01) == 0.0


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
