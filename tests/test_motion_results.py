"""The chapter's 21.1 and 21.6 claims, measured on our model."""

import numpy as np
import pytest

from cx4_suite import suite


def _metrics(task, **kwargs):
  env = suite.load('cx4', task, task_kwargs=kwargs)
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(np.zeros(0))
  return env.task.episode_metrics(env.physics)


@pytest.fixture(scope='module')
def moves():
  return {profile: _metrics('move', profile=profile)
          for profile in ('step', 'linear', 'trapezoid')}


def test_step_command_is_the_most_violent(moves):
  step, linear, trapezoid = moves['step'], moves['linear'], moves['trapezoid']
  for name in ('peak_speed', 'peak_acceleration', 'peak_joint_speed'):
    assert step[name] > 5 * max(linear[name], trapezoid[name]), name


def test_trapezoid_bounds_the_acceleration(moves):
  """The trapezoid's measured peak acceleration is the lowest, close to its 0.9 m/s^2 limit."""
  trapezoid = moves['trapezoid']['peak_acceleration']
  assert trapezoid < moves['linear']['peak_acceleration'] < moves['step']['peak_acceleration']
  assert trapezoid < 0.9 * 1.1


def test_trapezoid_speed_stays_at_its_cruise_speed(moves):
  assert moves['trapezoid']['peak_speed'] == pytest.approx(0.18, rel=0.02)
  assert moves['linear']['peak_speed'] == pytest.approx(0.2915 / (91 * 0.02), rel=0.02)


def test_every_command_arrives(moves):
  for metrics in moves.values():
    assert metrics['final_error'] < 2e-4


def test_move_task_aliases_fix_the_profile():
  env = suite.load('cx4', 'move_linear')
  assert env.task.profile == 'linear'
  with pytest.raises(TypeError, match='profile'):
    suite.load('cx4', 'move_step', task_kwargs={'profile': 'linear'})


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
