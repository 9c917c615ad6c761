"""reach and reach_easy: the two levels' targets, tolerances, shaping and steps, and their
parameters refused by name out of range."""

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import suite
from cx4_suite.tasks import reach


def _targets(task_name, seeds, **kwargs):
  """Returns (target, where the tool point started) of one episode each."""
  env = suite.load('cx4', task_name, task_kwargs={**kwargs, 'random': 0})
  pairs = []
  for _ in seeds:
    env.reset()
    pairs.append((env.task.target.copy(), env.physics.end_effector_position()))
  return pairs


def test_reach_easy_targets_lie_within_15_cm_of_the_start_and_beyond_5():
  distances = [np.linalg.norm(t - s) for t, s in _targets('reach_easy', range(50))]
  assert 0.05 < min(distances) and max(distances) <= 0.15
  assert max(distances) > 0.13  # the whole range is used, not a corner of it


def test_reach_targets_start_5_to_30_cm_away():
  distances = [np.linalg.norm(t - s) for t, s in _targets('reach', range(50))]
  assert 0.05 < min(distances) < 0.08 and 0.25 < max(distances) <= 0.30


@pytest.mark.parametrize('task_name, shaping_range', [('reach', 0.5), ('reach_easy', 0.2)])
def test_the_dense_shaping_falls_linearly_to_zero_at_the_levels_range(task_name,
                                                                      shaping_range):
  env = suite.load('cx4', task_name, task_kwargs={'action': 'ee_delta',
                                                  'terminate_on_success': False})
  env.reset()
  tool = env.physics.end_effector_position()
  for distance, expected in ((0.5 * shaping_range, 0.45), (0.999 * shaping_range, 0.0009),
                             (shaping_range, 0.0), (2 * shaping_range, 0.0)):
    env.task.target = tool + [distance, 0.0, 0.0]
    assert env.task.get_reward(env.physics) == pytest.approx(expected, abs=1e-9), distance


def test_a_full_action_moves_the_reference_by_the_action_scale():
  for task_name, step in (('reach', 0.005), ('reach_easy', 0.02)):
    env = suite.load('cx4', task_name, task_kwargs={'action': 'ee_delta'})
    time_step = env.reset()
    before = time_step.observation['reference_position']
    after = env.step(np.array([0.0, 1.0, 0.0, 0.0, -1.0])).observation['reference_position']
    np.testing.assert_allclose(after - before, [0.0, step, 0.0], atol=1e-12)


@pytest.mark.slow
def test_a_random_policy_succeeds_in_a_fair_share_of_reach_easy_episodes_and_hardly_on_reach():
  """README: 17% of 200 episodes of reach_easy, 1 of 200 of reach (the same random actions)."""
  shares = {}
  for task_name in ('reach_easy', 'reach'):
    env = suite.load('cx4', task_name, task_kwargs={'action': 'ee_delta', 'random': 0})
    random = np.random.RandomState(0)
    successes = 0
    for _ in range(200):
      time_step = env.reset()
      while not time_step.last():
        time_step = env.step(random.uniform(-1, 1, 5))
      successes += env.task.success_metrics()['any_success']
    shares[task_name] = successes / 200
  assert shares == {"reach_easy": 0.17, "reach": 0.005}, shares


@pytest.mark.parametrize('kwargs, message', [
    ({'tolerance': 0.0}, 'tolerance must be'),
    ({'tolerance': 0.2}, 'tolerance must be'),
    ({'target_distance': 0.005}, 'target_distance must be'),
    ({'shaping_range': 0.005}, 'shaping_range must be'),
    ({'shaping_range': 3.0}, 'shaping_range must be'),
    ({'action': 'ee_delta', 'action_scale': 0.0005}, 'action_scale must be'),
    ({'action': 'ee_delta', 'action_scale': 0.06}, 'action_scale must be'),
    ({'action': 'joint', 'action_scale': 0.02}, "with action='joint' the actions are joint"),
])
def test_reach_parameters_out_of_range_are_refused_by_name(kwargs, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    suite.load('cx4', 'reach', task_kwargs=kwargs)


def test_the_bounds_of_the_parameters_are_inside():
  env = suite.load('cx4', 'reach', task_kwargs={'action': 'ee_delta', 'tolerance': 0.1,
                                                'action_scale': 0.05, 'shaping_range': 2.0})
  assert (env.task.tolerance, env.task.action_scale, env.task.shaping_range) == (0.1, 0.05, 2.0)
  assert suite.load('cx4', 'reach', task_kwargs={'action': 'ee_delta',
                                                 'action_scale': 0.001}).task.action_scale == 0.001


def test_a_target_distance_no_target_can_meet_is_refused_at_load():
  """The sector's nearest points lie about 5.2 cm from the tool point's start."""
  with pytest.raises(errors.InvalidParameterError, match='target_distance=0.045: no target'):
    suite.load('cx4', 'reach', task_kwargs={'tolerance': 0.04, 'target_distance': 0.045})
  env = suite.load('cx4', 'reach', task_kwargs={'tolerance': 0.04, 'target_distance': 0.07})
  env.reset()
  assert 0.04 < np.linalg.norm(env.task.target - env.physics.end_effector_position()) <= 0.07
  assert reach.MAX_TARGET_DRAWS == 1000
