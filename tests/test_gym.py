"""The tasks as Gymnasium environments: env_checker, spaces, seeds, ends, info, goals, experts,
specs, registration, vector environments and rendering."""

import functools
import importlib
import json
import subprocess
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip('gymnasium')

# pylint: disable=wrong-import-position
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils import env_checker

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import gym as cx4_gym
from cx4_suite import suite
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import reach
from cx4_suite.tasks import time_limits
import conftest  # pylint: disable=wrong-import-order

SHORT = 0.5  # s
SHORT_STEPS = 25  # control steps in SHORT
RANDOM_TIME = 2.0  # s of a random policy's episode
HOLD_ACTION = conftest.HOME_ACTION  # the home pose, fingers closed
HOLD_OBSERVATIONS = {'joint_positions': 8, 'joint_velocities': 8, 'end_effector_position': 3}
AGENT = {'controller': 'agent'}
AGENT_TASKS = ('pick_place', 'pick_place_friction', 'stack', 'reach')
TASK_KWARGS = {  # short episodes where a task takes a time limit its plan allows
    'pick_place': conftest.FAST_PICK_PLACE,
    'hold': {'time_limit': SHORT},
    'reach': {'time_limit': SHORT},
}
FORMS = {'dict': {}, 'flat': {'flatten_observation': True}, 'goal': {'goal_conditioned': True}}
GOAL_KEYS = ['observation', 'achieved_goal', 'desired_goal']
PICK_PLACE_GOAL_INFO = {'reach_distance', 'closure', 'held', 'released', 'object_speed',
                        'collided'}
SEED = 7
BIG_SEED = 2 ** 40 + 3  # above numpy RandomState's 32-bit seeds, as Minari's automatic ones
# The checker's expected advice: dm_control observations are unbounded, actions are joint ranges.
pytestmark = [pytest.mark.filterwarnings('ignore:.*infinity:UserWarning'),
              pytest.mark.filterwarnings('ignore:.*symmetric and normalized space:UserWarning')]


def agent_kwargs(task_name, **kwargs):
  """Returns short-episode task kwargs of an agent task."""
  base = {'time_limit': SHORT} if task_name == 'reach' else dict(AGENT, time_limit=SHORT)
  return dict(base, **kwargs)


def run(env, policy, seed=SEED):
  """Runs one episode; returns the observations after each step, rewards, infos and the end."""
  observation, _ = env.reset(seed=seed)
  observations, rewards, infos = [], [], []
  terminated = truncated = False
  while not (terminated or truncated):
    observation, reward, terminated, truncated, info = env.step(policy(observation))
    observations.append(observation)
    rewards.append(reward)
    infos.append(info)
  return observations, np.array(rewards), infos, (terminated, truncated)


@pytest.mark.slow
@pytest.mark.parametrize('task_name', list(suite.SUITE.keys()))
def test_every_task_passes_the_env_checker(task_name):
  env = cx4_gym.make_gym_env(task_name, TASK_KWARGS.get(task_name, {}))
  env_checker.check_env(env, skip_render_check=True, skip_close_check=True)
  assert isinstance(env.observation_space, gymnasium.spaces.Dict)


@pytest.mark.slow
@pytest.mark.parametrize('form', list(FORMS))
@pytest.mark.parametrize('reward', ['dense', 'sparse'])
@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
@pytest.mark.parametrize('task_name', AGENT_TASKS)
def test_every_agent_mode_passes_the_env_checker(task_name, action, reward, form):
  env = cx4_gym.make_gym_env(task_name, agent_kwargs(task_name, action=action, reward=reward),
                             **FORMS[form])
  env_checker.check_env(env, skip_render_check=True, skip_close_check=True)
  if form == 'flat':
    assert isinstance(env.observation_space, gymnasium.spaces.Box)
  else:
    assert list(env.observation_space.keys())[:3] == (
        GOAL_KEYS if form == 'goal' else list(env.dm_env.observation_spec())[:3])


@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
@pytest.mark.parametrize('flatten', [False, True])
def test_hold_passes_the_env_checker_in_both_action_modes(action, flatten):
  env = cx4_gym.make_gym_env('hold', {'time_limit': SHORT, 'action': action},
                             flatten_observation=flatten)
  env_checker.check_env(env, skip_render_check=True, skip_close_check=True)


def test_the_env_checker_renders_and_closes_a_goal_conditioned_env():
  env = cx4_gym.make_gym_env('reach', {'time_limit': SHORT}, goal_conditioned=True,
                             render_mode='rgb_array', render_kwargs={'width': 64, 'height': 48})
  env_checker.check_env(env)
  env.close()


def test_scripted_pick_place_terminates_and_a_step_after_the_end_needs_a_reset():
  env = cx4_gym.make_gym_env('pick_place', conftest.FAST_PICK_PLACE)
  assert env.action_space.shape == (0,)
  with pytest.raises(gymnasium.error.ResetNeeded, match='call reset'):
    env.step(np.zeros(0))
  _, rewards, infos, end = run(env, lambda observation: np.zeros(0))
  assert (len(rewards), end) == (conftest.FAST_STEPS, (True, False))
  assert 0.0 <= rewards[-1] <= 1.0
  assert infos[-1] == {'is_success': True, 'failure_reason': ''}
  with pytest.raises(gymnasium.error.ResetNeeded, match='call reset'):
    env.step(np.zeros(0))


def test_move_ends_truncated_as_its_task_ends_with_discount_one():
  env = cx4_gym.make_gym_env('move')
  assert env.spec.max_episode_steps == round(env.dm_env.task.horizon / 0.02)
  _, _, infos, end = run(env, lambda observation: np.zeros(0))
  assert end == (False, True)
  assert infos[-1]['is_success']


def test_agent_spaces_follow_the_dm_control_specs_and_take_actions_at_the_bounds():
  env = cx4_gym.make_gym_env('hold', {'time_limit': SHORT})
  spec = suite.load('cx4', 'hold', task_kwargs={'time_limit': SHORT}).action_spec()
  assert env.action_space.dtype == np.float32
  np.testing.assert_array_equal(env.action_space.low, spec.minimum)
  np.testing.assert_array_equal(env.action_space.high, spec.maximum)
  assert {key: space.shape for key, space in env.observation_space.items()} == {
      key: (size,) for key, size in HOLD_OBSERVATIONS.items()}
  env.reset(seed=0)
  for bound in (env.action_space.low, env.action_space.high):
    for action in (bound, bound.astype(np.float64)):
      env.step(action)
  with pytest.raises(errors.InvalidActionError, match=r'outside its range \[-1, 1\]'):
    env.step(np.full(7, 1.001, dtype=np.float32))
  flat = cx4_gym.make_gym_env('hold', {'time_limit': SHORT}, flatten_observation=True)
  assert flat.observation_space.shape == (sum(HOLD_OBSERVATIONS.values()),)


def test_observations_match_dm_control_and_reset_seeds_are_reproducible():
  env = cx4_gym.make_gym_env('hold', {'time_limit': SHORT})
  observation, _ = env.reset(seed=4)
  dm_env = suite.load('cx4', 'hold', task_kwargs={'time_limit': SHORT, 'random': 4})
  expected = dm_env.reset().observation
  for key, value in expected.items():
    np.testing.assert_array_equal(observation[key], value)
  flat = cx4_gym.make_gym_env('hold', {'time_limit': SHORT}, flatten_observation=True)
  np.testing.assert_array_equal(flat.reset(seed=4)[0], np.concatenate(list(expected.values())))


@pytest.mark.parametrize('seed', [SEED, BIG_SEED])
def test_the_same_seed_gives_the_same_randomised_episode_bit_for_bit(seed):
  env = cx4_gym.make_gym_env('pick_place', dict(AGENT, randomize=True, time_limit=SHORT),
                             flatten_observation=True)
  env.action_space.seed(0)
  actions = [env.action_space.sample() for _ in range(5)]

  def episode(reset_seed):
    first, _ = env.reset(seed=reset_seed)
    return [first] + [env.step(action)[0] for action in actions]

  first = episode(seed)
  episode(seed + 1)
  np.testing.assert_array_equal(episode(seed), first)
  assert not np.array_equal(episode(seed + 1)[0], first[0])


def test_info_has_the_same_keys_at_reset_and_every_step():
  env = cx4_gym.make_gym_env('pick_place', agent_kwargs('pick_place'), goal_conditioned=True)
  _, info = env.reset(seed=0)
  assert set(info) == ({'is_success', 'failure_reason', 'goal_distance_xy', 'goal_height_error'}
                       | PICK_PLACE_GOAL_INFO)
  assert info['is_success'] is False
  assert info['failure_reason'] == ''  # nothing has failed before the episode ends
  assert info['goal_distance_xy'] > 0.1
  _, _, infos, end = run(env, lambda observation: env.action_space.sample())
  assert end == (False, True)
  assert all(set(step_info) == set(info) for step_info in infos)
  assert all(step_info['failure_reason'] == '' for step_info in infos[:-1])
  assert infos[-1]['failure_reason'].startswith('timeout:')
  reach = cx4_gym.make_gym_env('reach', {'time_limit': SHORT}, goal_conditioned=True)
  observation, info = reach.reset(seed=0)
  assert set(info) == {'is_success', 'failure_reason', 'distance'}  # no time: the reward is Markov
  assert info['distance'] == pytest.approx(
      np.linalg.norm(observation['achieved_goal'] - observation['desired_goal']))


@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_the_gym_expert_succeeds_on_pick_place_and_a_random_policy_does_not(action):
  env = cx4_gym.make_gym_env('pick_place', dict(AGENT, action=action, randomize=True))
  expert = cx4_gym.expert_policy(gymnasium.wrappers.TimeLimit(env, 10 ** 6))
  action_taken = expert(env.reset(seed=SEED)[0])
  assert action_taken.dtype == np.float32 and env.action_space.contains(action_taken)
  _, _, infos, end = run(env, expert)
  assert end == (True, False)
  assert infos[-1]['is_success'] and infos[-1]['failure_reason'] == ''
  assert infos[-1]['goal_distance_xy'] <= manipulation.TOLERANCE.xy
  randomly = cx4_gym.make_gym_env('pick_place', dict(AGENT, action=action, randomize=True,
                                                     time_limit=RANDOM_TIME))
  randomly.action_space.seed(0)
  _, _, infos, end = run(randomly, lambda observation: randomly.action_space.sample())
  assert end == (False, True)
  assert infos[-1]['is_success'] is False and infos[-1]['failure_reason']


def test_expert_policy_names_what_it_needs():
  with pytest.raises(errors.InvalidParameterError, match='needs a cx4 Gymnasium environment'):
    cx4_gym.expert_policy(object())
  with pytest.raises(errors.UnknownNameError, match='has no expert policy'):
    cx4_gym.expert_policy(cx4_gym.make_gym_env('hold', {'time_limit': SHORT}))


@pytest.mark.parametrize('task_name, task_kwargs', [
    ('pick_place', dict(AGENT, reward='dense')),
    ('pick_place', dict(AGENT, reward='sparse', action='ee_delta', randomize=True)),
    ('stack', dict(AGENT, reward='dense')),
    ('reach', {'reward': 'dense'}),
])
def test_compute_reward_equals_the_step_rewards_over_an_expert_episode(task_name, task_kwargs):
  env = cx4_gym.make_gym_env(task_name, task_kwargs, goal_conditioned=True)
  observations, rewards, infos, _ = run(env, cx4_gym.expert_policy(env))
  achieved = np.array([observation['achieved_goal'] for observation in observations])
  desired = np.array([observation['desired_goal'] for observation in observations])
  assert infos[-1]['is_success']
  batched = env.unwrapped.compute_reward(achieved, desired, infos)
  assert batched.shape == rewards.shape
  np.testing.assert_array_equal(batched, rewards)
  singly = [env.unwrapped.compute_reward(one_achieved, one_desired, info)
            for one_achieved, one_desired, info in zip(achieved, desired, infos)]
  assert all(isinstance(reward, float) for reward in singly)
  np.testing.assert_array_equal(singly, rewards)


@pytest.mark.parametrize('task_name', ['pick_place', 'reach'])
def test_relabelled_goals_where_the_goal_was_achieved_give_the_success_reward(task_name):
  env = cx4_gym.make_gym_env(task_name, agent_kwargs(task_name, reward='sparse'),
                             goal_conditioned=True)
  env.reset(seed=0)
  observation, reward, _, _, info = env.step(cx4_gym.expert_policy(env)(None))
  achieved = observation['achieved_goal']
  assert reward == -1.0  # sparse, ending on success: -1 a step before it, 0 on it
  assert env.unwrapped.compute_reward(achieved, achieved.copy(), info) == 0.0
  far = achieved + np.array([0.1, 0.0, 0.0])
  np.testing.assert_array_equal(
      env.unwrapped.compute_reward(np.stack([achieved, achieved]), np.stack([achieved, far]),
                                   [info, info]), [0.0, -1.0])


def test_compute_reward_takes_her_replay_buffers_call():
  """stable-baselines3's HerReplayBuffer: float32 (n, 3) goals, an object array of info dicts."""
  env = cx4_gym.make_gym_env('pick_place', agent_kwargs('pick_place'), goal_conditioned=True)
  env.reset(seed=0)
  steps = [env.step(env.action_space.sample()) for _ in range(6)]
  achieved = np.array([step[0]['achieved_goal'] for step in steps], dtype=np.float32)
  desired = np.roll(achieved, 1, axis=0)  # 'future'-style relabelled goals
  infos = np.array([step[4] for step in steps])
  assert infos.dtype == object and infos.shape == (6,)
  rewards = env.unwrapped.compute_reward(achieved, desired, infos)
  assert rewards.shape == (6,) and rewards.dtype == np.float64
  # Ending on success (the default): below -0.1 short of success, 0 for a relabelled success.
  assert np.all((rewards >= -1.0) & ((rewards <= -0.1) | (rewards == 0.0)))
  assert np.any(rewards == 0.0)  # the object at rest: a goal rolled onto it succeeds
  with pytest.raises(errors.InvalidParameterError, match="'copy_info_dict': True"):
    env.unwrapped.compute_reward(achieved, desired, [{} for _ in steps])


def test_goal_conditioned_refuses_tasks_without_goals_and_flattening():
  for task_name, task_kwargs in [('pick_place', conftest.FAST_PICK_PLACE),
                                 ('hold', {'time_limit': SHORT})]:
    with pytest.raises(errors.InvalidParameterError,
                       match='goal_conditioned=True needs a task with goals'):
      cx4_gym.make_gym_env(task_name, task_kwargs, goal_conditioned=True)
  with pytest.raises(errors.InvalidParameterError, match='flatten_observation must be False'):
    cx4_gym.make_gym_env('reach', goal_conditioned=True, flatten_observation=True)


def test_the_spec_rebuilds_an_equal_environment():
  scene = [composers.set_object_mass(0.05)]
  env = cx4_gym.make_gym_env(
      'pick_place', dict(AGENT, time_limit=SHORT, object_xy=(0.17, 0.29), scene=scene),
      goal_conditioned=True)
  spec = env.spec
  assert (spec.id, spec.entry_point, spec.max_episode_steps) == (
      'cx4/pick_place-v0', 'cx4_suite.gym:make_gym_env', SHORT_STEPS)
  assert spec.kwargs['task_kwargs']['scene'] == [scene[0].to_dict()]
  json.dumps(spec.kwargs)
  assert EnvSpec.from_json(spec.to_json()) == spec
  remade = gymnasium.make(spec)
  assert remade.spec == spec
  assert remade.observation_space == env.observation_space
  assert remade.action_space == env.action_space
  env.action_space.seed(1)
  actions = [env.action_space.sample() for _ in range(SHORT_STEPS)]
  for first, second in zip(run(env, _replay(actions))[0], run(remade, _replay(actions))[0]):
    for key in GOAL_KEYS:
      np.testing.assert_array_equal(first[key], second[key])


def _replay(actions):
  """Returns a policy that plays `actions` in order."""
  remaining = iter(actions)
  return lambda observation: next(remaining)


def test_arguments_without_a_json_form_are_refused():
  with pytest.raises(errors.InvalidParameterError, match='task_kwargs must hold only numbers'):
    cx4_gym.make_gym_env('reach', {'random': np.random.RandomState(0)})


def test_bad_task_kwargs_and_render_settings_raise_clear_errors():
  with pytest.raises(ValueError, match=r'v_max must be a finite number in \[0.01, 2\]'):
    cx4_gym.make_gym_env('pick_place', {'v_max': 9.0})
  with pytest.raises(errors.InvalidParameterError, match="render_mode must be None or one of"):
    cx4_gym.make_gym_env('reach', render_mode='human')
  with pytest.raises(errors.UnknownParameterError, match="no setting 'fps'; valid settings"):
    cx4_gym.make_gym_env('reach', render_mode='rgb_array', render_kwargs={'fps': 10})


def test_render_returns_frames_through_the_camera_preset():
  env = cx4_gym.make_gym_env('reach', {'time_limit': SHORT}, render_mode='rgb_array',
                             render_kwargs={'camera': 'top', 'width': 80, 'height': 60})
  env.reset(seed=0)
  frame = env.render()
  assert frame.shape == (60, 80, 3) and frame.dtype == np.uint8
  assert env.metadata['render_fps'] == 50.0
  env.close()
  env.close()
  assert cx4_gym.make_gym_env('reach', {'time_limit': SHORT}).render() is None


def test_registered_ids_make_environments_that_truncate_at_the_time_limit():
  ids = cx4_gym.register_gym_envs()
  with_controller = [name for name in suite.SUITE.keys()
                     if 'controller' in suite.tunable_parameters(name)]
  assert with_controller == ['pick_place', 'pick_place_friction', 'stack', 'sort']
  assert sorted(ids) == sorted([f'cx4/{name}-v0' for name in suite.SUITE.keys()]
                               + [f'cx4/{name}_agent-v0' for name in with_controller])
  assert cx4_gym.register_gym_envs() == ids
  assert gymnasium.spec('cx4/reach-v0').kwargs == {'task_name': 'reach'}
  env = gymnasium.make('cx4/hold-v0', task_kwargs={'time_limit': SHORT})
  env.reset(seed=0)
  outcomes = [env.step(HOLD_ACTION)[2:4] for _ in range(SHORT_STEPS)]
  assert outcomes[-1] == (False, True)
  assert not any(any(outcome) for outcome in outcomes[:-1])
  env.close()


@pytest.mark.slow
def test_importing_cx4_suite_gym_registers_every_task_in_a_fresh_process():
  code = ('import gymnasium, dm_control.suite, cx4_suite;'
          ' before = [i for i in gymnasium.registry if i.startswith("cx4/")];'
          ' env = gymnasium.make("cx4_suite.gym:cx4/pick_place-v0",'
          '                      task_kwargs={"controller": "agent", "time_limit": 0.5});'
          ' env.reset(seed=0);'
          ' print(len(before), "cx4" in dm_control.suite._DOMAINS,'
          '       sum(i.startswith("cx4/") for i in gymnasium.registry),'
          '       env.step(env.action_space.sample())[2:4])')
  result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120, check=True, cwd='/')
  assert result.stdout.split() == ['0', 'False', str(len(suite.SUITE.keys()) + 4), '(False,',
                                   'False)']


@pytest.mark.slow
def test_async_vector_env_with_spawned_workers_steps():
  make = functools.partial(gymnasium.make, 'cx4_suite.gym:cx4/reach-v0',
                           task_kwargs={'time_limit': SHORT}, goal_conditioned=True)
  envs = gymnasium.vector.AsyncVectorEnv([make, make], context='spawn')
  try:
    observations, infos = envs.reset(seed=[0, 1])
    assert observations['desired_goal'].shape == (2, 3)
    assert not np.array_equal(*observations['desired_goal'])
    assert infos['is_success'].tolist() == [False, False]
    envs.action_space.seed(0)
    for _ in range(3):
      observations, rewards, _, _, _ = envs.step(envs.action_space.sample())
    assert observations['observation'].shape[0] == 2 and rewards.shape == (2,)
  finally:
    envs.close()


def test_a_missing_gymnasium_is_a_missing_extra(monkeypatch):
  monkeypatch.setitem(sys.modules, 'gymnasium', None)
  monkeypatch.delitem(sys.modules, 'cx4_suite.gym')
  with pytest.raises(errors.MissingExtraError, match=r"pip install 'cx4_suite\[gym\]'"):
    importlib.import_module('cx4_suite.gym')


def test_compute_reward_refuses_goals_and_infos_that_do_not_match():
  env = cx4_gym.make_gym_env('pick_place', agent_kwargs('pick_place'), goal_conditioned=True)
  _, info = env.reset(seed=0)
  compute = env.unwrapped.compute_reward
  three, rows = np.zeros(3), np.zeros((4, 3))
  cases = [((np.zeros((5, 3)), np.zeros((3, 3)), [info] * 4), 'same shape'),
           ((rows, rows, info), r'\(4, 3\) goals takes 4 infos, one a row, got one dict'),
           ((rows, rows, [info]), r'takes 4 infos, one a row, got 1 infos'),
           ((three, three, [info] * 4), r'\(3,\) goals takes one info dict'),
           ((np.zeros(2), np.zeros(2), info), r'shape \(3,\) or \(n, 3\), got shape \(2,\)'),
           ((np.array([np.nan, 0.0, 0.0]), three, info), 'achieved_goal must be finite')]
  for arguments, message in cases:
    with pytest.raises(errors.InvalidParameterError, match=message):
      compute(*arguments)


@pytest.mark.parametrize('render_kwargs, error, message', [
    ({'width': -1}, errors.InvalidParameterError,
     r"render_kwargs\['width'\] must be a whole number of pixels in \[1, \d+\], got -1"),
    ({'height': 2.5}, errors.InvalidParameterError, r"render_kwargs\['height'\] must be"),
    ({'camera': 'nowhere'}, errors.UnknownNameError, 'nowhere'),
    ({'overlay': 'yes'}, errors.InvalidParameterError, r"render_kwargs\['overlay'\]"),
])
def test_render_kwargs_are_checked_when_the_environment_is_made(render_kwargs, error, message):
  with pytest.raises(error, match=message):
    cx4_gym.make_gym_env('hold', {'time_limit': SHORT}, render_mode='rgb_array',
                         render_kwargs=render_kwargs)


def test_registered_ids_carry_the_default_time_limit_in_steps():
  assert gymnasium.spec('cx4/reach-v0').max_episode_steps == round(reach.TIME_LIMIT / 0.02)
  assert gymnasium.spec('cx4/pick_place-v0').max_episode_steps == round(
      time_limits.TIME_LIMIT / 0.02)  # the scripted default, longer than an agent's 12 s
  sort_horizon = cx4_gym.make_gym_env('sort').dm_env.task.horizon
  assert gymnasium.spec('cx4/sort-v0').max_episode_steps == round(sort_horizon / 0.02) == 4000
  env = gymnasium.make('cx4/reach-v0')
  assert env.spec.max_episode_steps == 300
  env.reset(seed=0)
  steps, done = 0, False
  while not done:
    *_, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
    steps, done = steps + 1, terminated or truncated
  assert steps == 300 and truncated


@pytest.mark.parametrize('task_name, steps', [('pick_place', 600), ('pick_place_friction', 600),
                                              ('stack', 600), ('sort', 1200)])
def test_agent_ids_carry_the_agents_own_episode_length_and_its_action_mode(task_name, steps):
  """README: cx4/<task>_agent-v0 is the agent variant in ee_delta, 12 s (600 steps) an object
  placed; task_kwargs add to those defaults, and may change them."""
  env = gymnasium.make(f'cx4/{task_name}_agent-v0', task_kwargs={'randomize': True})
  task = env.unwrapped.dm_env.task
  assert env.spec.max_episode_steps == steps == round(task.horizon / 0.02)
  assert task.actions.mode == 'ee_delta' and task.randomize and env.action_space.shape == (5,)
  joint = gymnasium.make(f'cx4/{task_name}_agent-v0', task_kwargs={'action': 'joint'})
  assert joint.unwrapped.dm_env.task.actions.mode == 'joint'
  with pytest.raises(errors.InvalidParameterError, match='task_kwargs must be None or a dict'):
    cx4_gym.make_agent_env(task_name, task_kwargs=['randomize'])


def test_the_goal_conditioned_observation_leaves_out_what_shows_the_goal():
  """HER relabels 'desired_goal'; an 'observation' that still showed the episode's own target
  would contradict every relabelled goal. At reset two reach episodes differ in the target
  alone: their 'observation's are equal, their desired goals not."""
  env = cx4_gym.make_gym_env('reach', {'action': 'ee_delta'}, goal_conditioned=True)
  first, _ = env.reset(seed=0)
  second, _ = env.reset(seed=1)
  np.testing.assert_array_equal(first['observation'], second['observation'])
  assert np.linalg.norm(first['desired_goal'] - second['desired_goal']) > 0.01
  full = cx4_gym.make_gym_env('reach', {'action': 'ee_delta'}, flatten_observation=True)
  assert env.observation_space['observation'].shape[0] == full.observation_space.shape[0] - 6
  place = cx4_gym.make_gym_env('pick_place', agent_kwargs('pick_place'), goal_conditioned=True)
  flat = cx4_gym.make_gym_env('pick_place', agent_kwargs('pick_place'), flatten_observation=True)
  # goal_xy (2) and object_to_goal (3) are left out
  assert place.observation_space['observation'].shape[0] == flat.observation_space.shape[0] - 5
