"""The move task, the chapter's 21.1 claims measured on our model: step, linear and trapezoid
commands."""

import pytest

from cx4_suite import evaluation
from cx4_suite import suite


def _metrics(task, **kwargs):
  return evaluation.run_episode(suite.load('cx4', task, task_kwargs=kwargs)).metrics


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
