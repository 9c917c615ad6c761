"""run_episode, evaluate and summarize: episode bookkeeping, divergence as a recorded failure."""

import json
import math

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import suite
import conftest  # pylint: disable=wrong-import-order

CONTROL_TIMESTEP = 0.02  # s, the cx4 tasks' control step
SHORT = 0.5  # s, an episode length that keeps tests fast
SHORT_STEPS = 25  # control steps in SHORT
HOLD_ACTION = conftest.HOME_ACTION  # the home pose, fingers closed
HUGE_VELOCITY = 1e10  # rad/s, far past what MuJoCo accepts


def hold_start_pose(time_step):
  """A policy for `hold` that commands the start pose every step."""
  del time_step
  return HOLD_ACTION


def _hold(**kwargs):
  return suite.load('cx4', 'hold', task_kwargs={'time_limit': SHORT, 'random': 0, **kwargs})


def _after_reset(env, change):
  """Makes every reset of `env` end with `change(physics)`."""
  initialize = env.task.initialize_episode

  def initialize_then_change(physics):
    initialize(physics)
    change(physics)
  env.task.initialize_episode = initialize_then_change


def test_an_agent_episode_runs_to_its_time_limit_and_says_why_it_failed():
  env = suite.load('cx4', 'pick_place', task_kwargs={'controller': 'agent', 'time_limit': SHORT,
                                                     'random': 0})
  result = evaluation.run_episode(env, lambda time_step: np.zeros(7))
  assert result.error is None
  assert result.steps == SHORT_STEPS
  assert result.sim_time == pytest.approx(SHORT)
  assert result.wall_time > 0
  assert result.success is False  # half a second of mid-range targets places nothing
  assert result.metrics['success'] is False
  assert result.metrics['failure_reason'].startswith(
      f'timeout: the time limit ended the episode at {SHORT:.2f} s; off_goal: the object rests'
      ' 0.3')
  assert result.metrics['final_distance'] == pytest.approx(0.30, abs=0.01)
  # Each of the 25 steps short of success costs 1 - shaping: more than 0.7 (the fingers are
  # far from the object), less than 1 (they are not infinitely far).
  assert -SHORT_STEPS < result.episode_return < -SHORT_STEPS * 0.7


def test_full_pick_place_succeeds_with_plain_metrics(default_pick_place):
  result = default_pick_place.result
  assert result.error is None
  assert result.success is True
  assert result.metrics['final_state'] == 'DONE'
  assert result.metrics['final_distance'] < 0.03
  assert result.sim_time == pytest.approx(result.steps * CONTROL_TIMESTEP)
  assert {type(v) for v in result.metrics.values()} <= {bool, int, float, str}
  assert json.loads(json.dumps(result.to_dict())) == result.to_dict()


def test_agent_episode_follows_its_policy():
  result = evaluation.run_episode(_hold(), hold_start_pose)
  assert result.error is None
  assert result.steps == SHORT_STEPS
  assert result.success is True
  assert result.metrics['joint_error'] < 0.01


def test_agent_task_without_policy_is_rejected():
  with pytest.raises(errors.InvalidParameterError, match=r'shape \(7,\).*policy=None'):
    evaluation.run_episode(_hold())


def test_scripted_task_rejects_a_policy():
  env = suite.load('cx4', 'pick_place')
  with pytest.raises(errors.InvalidParameterError, match='scripted.*takes no policy'):
    evaluation.run_episode(env, hold_start_pose)


def test_physics_error_ends_the_episode_as_a_failure_with_the_reason():
  env = _hold()
  _after_reset(env, lambda physics: physics.data.qvel.__setitem__(slice(None), HUGE_VELOCITY))
  result = evaluation.run_episode(env, hold_start_pose)
  assert result.error.startswith('PhysicsError: ')
  assert 'mjWARN_BAD' in result.error
  assert result.success is False
  assert result.metrics == {'success': False}
  assert result.steps == 0


def test_nan_in_qpos_is_a_divergence():
  env = _hold()
  _after_reset(env, lambda physics: physics.data.qpos.__setitem__(2, np.nan))
  result = evaluation.run_episode(env, hold_start_pose)
  assert result.error == 'SimulationDivergedError: qpos[2] = nan at t = 0.0000 s'
  assert result.success is False


def test_divergence_mid_episode_keeps_the_steps_before_it():
  env = _hold()
  after_step = env.task.after_step
  diverge_at = 4  # the step that diverges

  def after_step_then_nan(physics):
    after_step(physics)
    if round(physics.data.time / CONTROL_TIMESTEP) == diverge_at:
      physics.data.qacc[0] = np.inf
  env.task.after_step = after_step_then_nan
  result = evaluation.run_episode(env, hold_start_pose)
  assert result.error.startswith('SimulationDivergedError: qacc[0] = inf')
  assert result.steps == diverge_at - 1
  assert result.sim_time == pytest.approx((diverge_at - 1) * CONTROL_TIMESTEP)


def test_task_errors_during_a_step_are_recorded():
  env = _hold()

  def unstable(action, physics):
    raise errors.SimulationDivergedError('servo 3 saturated')
  env.task.before_step = unstable
  result = evaluation.run_episode(env, hold_start_pose)
  assert result.error == 'SimulationDivergedError: servo 3 saturated'


def test_out_of_range_action_is_recorded_not_clipped():
  result = evaluation.run_episode(_hold(), lambda time_step: HOLD_ACTION + 10.0)
  assert result.error.startswith('InvalidActionError: action[0] = 10.0 is outside its range')


def test_a_policy_that_raises_stops_the_episode_naming_it_the_original_chained():
  def broken(time_step):
    raise KeyError('bug in the policy')
  with pytest.raises(errors.PolicyError, match="raised KeyError: 'bug in the policy'") as raised:
    evaluation.run_episode(_hold(), broken)
  assert 'broken' in str(raised.value) and isinstance(raised.value.__cause__, KeyError)


@pytest.mark.slow
def test_evaluate_seeds_each_episode_and_matches_single_episodes():
  results = evaluation.evaluate('reach', episodes=3, seed=7, policy='expert')
  assert len(results) == 3
  assert len({result.metrics['final_distance'] for result in results}) == 3  # seeds differ
  for seed, result in zip((7, 8, 9), results):
    single, = evaluation.evaluate('reach', seed=np.int64(seed), policy='expert')
    assert single.metrics == result.metrics
    assert single.steps == result.steps
    assert single.success


def test_evaluate_records_a_divergence_and_goes_on(monkeypatch):
  load = evaluation.load

  def load_diverging_seed_1(task_name, task_kwargs, seed):
    env = load(task_name, task_kwargs, seed)
    if seed == 1:
      _after_reset(env, lambda physics: physics.data.qpos.__setitem__(0, np.nan))
    return env
  monkeypatch.setattr(evaluation, 'load', load_diverging_seed_1)
  results = evaluation.evaluate('hold', {'time_limit': SHORT}, episodes=3,
                                policy=hold_start_pose)
  assert [r.error is None for r in results] == [True, False, True]
  assert [r.success for r in results] == [True, False, True]
  assert results[1].error.startswith('SimulationDivergedError: qpos[0] = nan')


@pytest.mark.parametrize('kwargs, error, message', [
    ({'episodes': 0}, errors.InvalidParameterError, 'episodes must be an integer >= 1 and at most 4294967296, got 0'),
    ({'episodes': 1.5}, errors.InvalidParameterError, 'got 1.5'),
    ({'seed': -1}, errors.InvalidParameterError, r'seed must be an integer in \[0, 4294967295\]'),
    ({'seed': 2 ** 32 - 2, 'episodes': 3}, errors.InvalidParameterError,
     r'\[0, 4294967293\] for 3 episode'),
    ({'seed': True}, errors.InvalidParameterError, 'got True'),
    ({'task_kwargs': {'random': 3}}, errors.InvalidParameterError, 'must not set random'),
    ({'task_kwargs': {'speed': 3}}, errors.UnknownParameterError, "no parameter 'speed'"),
    ({'task_kwargs': {'v_max': -1}}, errors.InvalidParameterError, r'v_max .*\[0.01, 2\]'),
    ({'task_kwargs': {'time_limit': 10.0}}, errors.InvalidParameterError,
     r'time_limit = 10 s is shorter than the plan, which needs 18.28 s'),
])
def test_evaluate_rejects_bad_arguments(kwargs, error, message):
  with pytest.raises(error, match=message):
    evaluation.evaluate('pick_place', **kwargs)


def test_evaluate_rejects_an_unknown_task():
  with pytest.raises(errors.UnknownNameError, match="'pick'.*available: pick_place"):
    evaluation.evaluate('pick')


def test_tunable_parameters_and_description():
  assert evaluation.tunable_parameters('hold') == {'kp': 800.0, 'action': 'joint',
                                                   'time_limit': 5.0, 'scene': ()}
  assert evaluation.task_description('hold').startswith('Returns the hold task')
  with pytest.raises(errors.UnknownNameError, match="'nope'"):
    evaluation.tunable_parameters('nope')


def test_plain_metrics_converts_numpy_and_rejects_other_types():
  plain = evaluation.plain_metrics(
      {'success': np.bool_(True), 'count': np.int64(3), 'error': np.float32(0.5), 'state': 'DONE'})
  assert plain == {'success': True, 'count': 3, 'error': 0.5, 'state': 'DONE'}
  assert [type(v) for v in plain.values()] == [bool, int, float, str]
  with pytest.raises(TypeError, match="metric 'path' .* list"):
    evaluation.plain_metrics({'path': [1, 2]})


def test_to_dict_writes_non_finite_metrics_as_null():
  result = evaluation.EpisodeResult(success=False, metrics={'success': False, 'e': math.inf},
                                    steps=1, sim_time=0.02, wall_time=0.1)
  assert result.to_dict()['metrics'] == {'success': False, 'e': None}
  assert result.metrics['e'] == math.inf


def _record(params, success, error=None, **metrics):
  return {'params': params, 'metrics': {'success': success, **metrics}, 'error': error}


def test_summarize_groups_by_keys_with_success_rate_mean_and_worst():
  records = [
      _record({'v': 1, 'k': 'a'}, True, d=0.1, n=0, state='DONE'),
      _record({'v': 1, 'k': 'b'}, False, d=0.3, n=2),
      _record({'v': 2, 'k': 'a'}, True, d=0.2, n=1),
      _record({'v': 1, 'k': 'a'}, False, error='PhysicsError: boom'),
  ]
  by_v = evaluation.summarize(records, ['v'])
  assert [s['params'] for s in by_v] == [{'v': 1}, {'v': 2}]
  first = by_v[0]
  assert (first['runs'], first['errors'], first['successes']) == (3, 1, 1)
  assert first['success_rate'] == pytest.approx(1 / 3)
  assert first['metrics'] == {'d': {'mean': pytest.approx(0.2), 'worst': 0.3},
                              'n': {'mean': 1.0, 'worst': 2.0}}
  everything, = evaluation.summarize(records)
  assert everything['params'] == {}
  assert everything['runs'] == 4
  assert everything['success_rate'] == 0.5
  assert everything['metrics']['d']['worst'] == 0.3


def test_summarize_counts_an_errored_success_as_a_failure_and_null_as_nan():
  records = [_record({}, True, error='PhysicsError: x'), _record({}, True, d=None),
             _record({}, True, d=1.0)]
  summary, = evaluation.summarize(records)
  assert summary['success_rate'] == pytest.approx(2 / 3)
  assert math.isnan(summary['metrics']['d']['mean'])
  assert math.isnan(summary['metrics']['d']['worst'])



def test_a_policy_that_is_no_callable_is_refused_naming_it():
  with pytest.raises(errors.InvalidParameterError, match='policy must be a callable .* got 42'):
    evaluation.evaluate('reach', {'time_limit': 0.1}, policy=42)


def test_seeds_and_episodes_of_thousands_of_digits_are_refused_by_their_length():
  with pytest.raises(errors.InvalidParameterError, match='episodes must .* an integer of 5001'):
    evaluation.evaluate('move', episodes=10 ** 5000)
  with pytest.raises(errors.InvalidParameterError, match='seed must .* an integer of 5001'):
    evaluation.evaluate('move', seed=10 ** 5000)
