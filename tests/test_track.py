"""The track task, the chapter's 21.6 claims measured on our model: tracking error against kp
and speed."""

import pytest

from cx4_suite import evaluation
from cx4_suite import suite


def _metrics(task, **kwargs):
  return evaluation.run_episode(suite.load('cx4', task, task_kwargs=kwargs)).metrics


@pytest.fixture(scope='module')
def tracking():
  return {(kp, v_max): _metrics('track', kp=kp, v_max=v_max)
          for kp, v_max in [(800, 0.12), (800, 0.07), (1600, 0.07), (3200, 0.12), (3200, 0.07)]}


def test_low_gain_lags_clearly_more(tracking):
  for v_max in (0.07, 0.12):
    low = tracking[(800, v_max)]['max_tracking_error_mm']
    high = tracking[(3200, v_max)]['max_tracking_error_mm']
    assert low > 2.5 * high


def test_lag_grows_with_speed_and_shrinks_with_gain(tracking):
  errors = {key: m['max_tracking_error_mm'] for key, m in tracking.items()}
  assert errors[(800, 0.12)] > errors[(800, 0.07)] > errors[(1600, 0.07)] > errors[(3200, 0.07)]
  assert errors[(3200, 0.12)] > errors[(3200, 0.07)]


def test_chapter_setting_tracks_within_a_few_mm_and_arrives_within_1_mm(tracking):
  chosen = tracking[(3200, 0.07)]
  assert 0.5 < chosen['max_tracking_error_mm'] < 3.0
  assert chosen['final_error_mm'] < 1.0
  assert chosen['success']
