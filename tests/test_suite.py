"""suite.load behaves as dm_control's does, and every task passes dm_control's own suite checks."""

from unittest import mock

import numpy as np
import pytest
from dm_control import suite as dm_suite
from dm_control.rl import control

from cx4_suite import errors
from cx4_suite import suite
import conftest  # pylint: disable=wrong-import-order

TASKS = [name for _, name in suite.ALL_TASKS]
STEPS = 10


def _uniform_policy(spec, seed):
  random = np.random.RandomState(seed)
  return lambda time_step: random.uniform(spec.minimum, spec.maximum)


def _trajectory(task, seed, episodes=2):
  env = suite.load('cx4', task, task_kwargs={'random': seed})
  policy = _uniform_policy(env.action_spec(), seed)
  for _ in range(episodes):
    time_step = env.reset()
    yield time_step
    for _ in range(STEPS):
      time_step = env.step(policy(time_step))
      yield time_step


@pytest.fixture(scope='module', params=TASKS)
def loaded(request):
  """(task name, the task loaded with its defaults), once for the tests that read its
  model and specs or reset it before they step it."""
  return request.param, suite.load('cx4', request.param)


def test_task_tables():
  assert set(TASKS) == {'pick_place', 'pick_place_friction', 'stack', 'sort', 'move', 'move_step',
                        'move_linear', 'move_trapezoid', 'track', 'hold', 'reach',
                        'reach_easy'}
  assert set(suite.BENCHMARKING) <= set(suite.ALL_TASKS)
  assert ('cx4', 'pick_place') in suite.BENCHMARKING
  assert suite.TASKS_BY_DOMAIN['cx4'] == tuple(TASKS)


def test_unknown_domain_lists_the_available_ones():
  with pytest.raises(errors.UnknownNameError, match="'cartpole'.*available: cx4"):
    suite.load('cartpole', 'balance')


def test_unknown_task_lists_the_available_ones():
  with pytest.raises(ValueError, match="'pick'.*available: pick_place, pick_place_friction, stack, sort, move"):
    suite.load('cx4', 'pick')


def test_unknown_kwarg_lists_the_valid_ones():
  with pytest.raises(errors.UnknownParameterError,
                     match="no parameter 'speed'.*valid parameters: .*v_max"):
    suite.load('cx4', 'pick_place', task_kwargs={'speed': 0.1})


def test_components_have_names(loaded):
  raw = loaded[1].physics.model.ptr
  import mujoco  # pylint: disable=import-outside-toplevel
  kinds = [(mujoco.mjtObj.mjOBJ_BODY, raw.nbody), (mujoco.mjtObj.mjOBJ_JOINT, raw.njnt),
           (mujoco.mjtObj.mjOBJ_GEOM, raw.ngeom), (mujoco.mjtObj.mjOBJ_SITE, raw.nsite),
           (mujoco.mjtObj.mjOBJ_CAMERA, raw.ncam), (mujoco.mjtObj.mjOBJ_LIGHT, raw.nlight),
           (mujoco.mjtObj.mjOBJ_MATERIAL, raw.nmat), (mujoco.mjtObj.mjOBJ_TEXTURE, raw.ntex),
           (mujoco.mjtObj.mjOBJ_EQUALITY, raw.neq), (mujoco.mjtObj.mjOBJ_ACTUATOR, raw.nu)]
  for kind, count in kinds:
    for i in range(count):
      assert mujoco.mj_id2name(raw, kind, i), (kind, i)
  assert raw.ncam >= 2


@pytest.mark.slow
def test_time_steps_conform_to_specs(loaded):
  task, env = loaded
  observation_spec = env.observation_spec()
  for time_step in _trajectory(task, seed=1):
    assert set(time_step.observation) == set(observation_spec)
    for name, value in time_step.observation.items():
      observation_spec[name].validate(value)
    if time_step.first():
      assert time_step.reward is None and time_step.discount is None
    else:  # an agent that ends on success is paid one less a step (rewards.paid): in [-1, 0]
      low, high = (-1.0, 0.0) if getattr(env.task, 'terminate_on_success', False) else (0.0, 1.0)
      assert isinstance(time_step.reward, float) and low <= time_step.reward <= high
      assert isinstance(time_step.discount, float) and 0.0 <= time_step.discount <= 1.0


@pytest.mark.slow
@pytest.mark.parametrize('task', TASKS)
def test_identical_seeds_give_identical_trajectories(task):
  for first, second in zip(_trajectory(task, seed=3), _trajectory(task, seed=3)):
    assert first.step_type == second.step_type
    assert first.reward == second.reward and first.discount == second.discount
    for name in first.observation:
      np.testing.assert_array_equal(first.observation[name], second.observation[name])


@pytest.mark.parametrize('task', TASKS)
def test_environment_kwargs_are_passed_through(task):
  env = suite.load('cx4', task, environment_kwargs={'flat_observation': True})
  assert set(env.observation_spec()) == {control.FLAT_OBSERVATION_KEY}
  assert env.reset().observation[control.FLAT_OBSERVATION_KEY].ndim == 1


def test_observations_do_not_share_memory(loaded):
  env = loaded[1]
  first = env.reset()
  second = env.step(_start_action(env))
  for name, array in first.observation.items():
    assert not np.may_share_memory(array, second.observation[name]), name


def _start_action(env):
  """An action for any task: empty for a scripted one, holding the home pose for hold."""
  if env.action_spec().shape == (0,):
    return np.zeros(0)
  if env.task.action == 'joint':
    return conftest.home_action(env.physics.model)
  return np.zeros(env.action_spec().shape)


def _assert_colours(physics, reward):
  colours = physics.named.model.mat_rgba
  blend = reward ** 4
  for name in ('self', 'effector', 'target'):
    expected = blend * colours[name + '_highlight'] + (1 - blend) * colours[name + '_default']
    np.testing.assert_allclose(colours[name], expected)


@pytest.mark.parametrize('task', ['pick_place', 'track', 'hold'])
def test_visualize_reward_colours_follow_the_reward(task):
  env = suite.load('cx4', task, visualize_reward=True)
  assert env.task.visualize_reward
  with mock.patch.object(env.task, 'get_reward') as get_reward:
    get_reward.return_value = -3.0
    env.reset()
    _assert_colours(env.physics, 0.0)
    get_reward.return_value = 0.5
    env.step(_start_action(env))
    _assert_colours(env.physics, 0.5)
    get_reward.return_value = 2.0
    env.step(_start_action(env))
    _assert_colours(env.physics, 1.0)


def test_hold_task_rewards_holding_the_start_pose():
  env = suite.load('cx4', 'hold', task_kwargs={'time_limit': 1.0})
  time_step = env.reset()
  action = conftest.home_action(env.physics.model)
  rewards = []
  while not time_step.last():
    time_step = env.step(action)
    rewards.append(time_step.reward)
  assert len(rewards) == 50
  assert min(rewards) > 0.999
  assert env.task.episode_metrics(env.physics)['success']
  env.reset()
  turned = action.copy()
  turned[0] += 0.3 / 2.9671  # yaw 0.3 rad only: a mean error of 0.05 rad once the servo has moved
  for _ in range(50):
    time_step = env.step(turned)
  assert time_step.reward == pytest.approx(1 - 0.05 / 0.5, abs=0.005)
  assert not env.task.episode_metrics(env.physics)['success']


def test_register_makes_dm_control_load_reach_the_domain():
  assert 'cx4' not in dm_suite._DOMAINS  # pylint: disable=protected-access
  tables = dm_suite.ALL_TASKS, dm_suite.BENCHMARKING, dict(dm_suite.TASKS_BY_DOMAIN)
  suite.register()
  try:
    suite.register()  # idempotent
    env = dm_suite.load('cx4', 'track', task_kwargs={'kp': 1600})
    assert env.physics.model.actuator_gainprm[0, 0] == 1600
    with pytest.raises(errors.UnknownParameterError):
      dm_suite.load('cx4', 'track', task_kwargs={'gain': 1})
    assert ('cx4', 'pick_place') in dm_suite.ALL_TASKS
    assert ('cx4', 'pick_place') in dm_suite.BENCHMARKING
    assert ('cx4', 'hold') not in dm_suite.BENCHMARKING
    assert dm_suite.TASKS_BY_DOMAIN['cx4'] == tuple(TASKS)
    assert len(dm_suite.ALL_TASKS) == len(tables[0]) + len(TASKS)
    assert dm_suite.ALL_TASKS[:len(tables[0])] == tables[0]
  finally:
    del dm_suite._DOMAINS['cx4']  # pylint: disable=protected-access
    dm_suite.ALL_TASKS, dm_suite.BENCHMARKING = tables[:2]
    dm_suite.TASKS_BY_DOMAIN.clear()
    dm_suite.TASKS_BY_DOMAIN.update(tables[2])
