"""Hostile actions and hostile compute_reward calls: each draw is taken, or refused by one of
`cx4_suite.errors` naming what is wrong; never a raw exception, never a silent truncation."""

import hypothesis
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import suite

gym = pytest.importorskip('cx4_suite.gym')

FUZZ = hypothesis.settings(max_examples=150, deadline=None, derandomize=True, database=None,
                           suppress_health_check=list(hypothesis.HealthCheck))
MODES = {'joint': 7, 'ee_delta': 5}


def _values():
  return st.one_of(st.floats(-1.0, 1.0), st.floats(allow_nan=True, allow_infinity=True),
                   st.integers(-3, 3), st.booleans(), st.text(max_size=2),
                   st.complex_numbers(max_magnitude=2), st.none())


def _actions(size):
  floats = hnp.arrays(np.float64, st.sampled_from([(size,), (size - 1,), (size + 1,),
                                                   (1, size), ()]),
                      elements=st.floats(-1.5, 1.5) | st.sampled_from([np.nan, np.inf]))
  arrays = st.tuples(floats, st.sampled_from([np.float32, np.float64, np.int64, np.bool_,
                                              object])).map(
      lambda drawn: drawn[0].astype(drawn[1]) if drawn[1] is not np.int64
      else np.nan_to_num(drawn[0], posinf=2.0).astype(np.int64))
  masked = arrays.map(lambda array: np.ma.array(array, mask=np.zeros(array.shape, bool))
                      if array.dtype != object else array)
  return st.one_of(arrays, masked, st.lists(_values(), max_size=size + 1),
                   st.tuples(*[_values()] * size))


@pytest.fixture(scope='module', params=sorted(MODES))
def env(request):
  environment = suite.load('cx4', 'pick_place', task_kwargs={
      'controller': 'agent', 'action': request.param, 'time_limit': 600.0})
  environment.reset()
  return environment


@pytest.mark.slow
def test_property_an_action_is_taken_within_the_spec_or_refused(env):
  spec = env.action_spec()

  @FUZZ
  @hypothesis.given(_actions(spec.shape[0]))
  def check(action):
    try:
      env.step(action)
    except errors.InvalidActionError as error:
      assert str(error).startswith('action')
      return
    as_float = np.asarray(action, dtype=float)  # taken: it must have been a valid action
    assert as_float.shape == spec.shape and not np.ma.isMaskedArray(action)
    assert np.all((as_float >= -1.0) & (as_float <= 1.0))

  check()


def _goals():
  rows = st.integers(0, 4)
  shapes = st.one_of(st.just((3,)), rows.map(lambda n: (n, 3)),
                     st.sampled_from([(2,), (4,), (3, 2), (1, 1, 3)]))
  return shapes.flatmap(lambda shape: hnp.arrays(
      np.float64, shape, elements=st.floats(-1.0, 1.0) | st.just(np.nan)))


def _infos(info):
  return st.one_of(st.just(info), st.integers(0, 5).map(lambda n: [info] * n),
                   st.just([{}]), st.just(None))


@pytest.mark.slow
@pytest.mark.parametrize('task_name', ['pick_place', 'reach'])
def test_property_compute_reward_answers_row_for_row_or_refuses(task_name):
  kwargs = {'controller': 'agent'} if task_name == 'pick_place' else {}
  env = gym.make_gym_env(task_name, kwargs, goal_conditioned=True)
  _, info = env.reset(seed=0)
  compute = env.unwrapped.compute_reward

  @FUZZ
  @hypothesis.given(_goals(), _goals(), _infos(info))
  def check(achieved, desired, infos):
    try:
      rewards = compute(achieved, desired, infos)
    except errors.InvalidParameterError as error:
      assert error.parameter in ('achieved_goal', 'desired_goal', 'info') or 'info' in str(error)
      return
    assert achieved.shape == desired.shape and np.all(np.isfinite(achieved))
    if achieved.ndim == 1:
      assert isinstance(rewards, float) and isinstance(infos, dict)
    else:
      assert np.shape(rewards) == (achieved.shape[0],) == (len(infos),)

  check()
