"""Expert demonstrations as Minari datasets: the demos command, the dataset, its environment
recovered in a fresh process, and the errors."""

import json
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip('gymnasium')
minari = pytest.importorskip('minari')

# pylint: disable=wrong-import-position
from cx4_suite import cli
from cx4_suite import demos
from cx4_suite import errors
from cx4_suite import gym as cx4_gym
from cx4_suite import suite
from cx4_suite.tasks import experts
from cx4_suite.tasks import time_limits
import conftest  # pylint: disable=wrong-import-order

DATASET_ID = 'cx4/pick_place/expert-v0'
EPISODES = 2
SEED = 3
ACTION_STEPS = 40  # recorded actions replayed in the recovered environment
# Replays an episode's first actions in the recovered environment, in a fresh process, and
# prints whether the observations are those recorded.
REPLAY = '''
import json, sys
import minari, numpy as np
dataset = minari.load_dataset(sys.argv[1])
episode = dataset[0]
env = dataset.recover_environment()
observation, info = env.reset(seed=int(sys.argv[2]))
same = []
for step, action in enumerate(episode.actions[:int(sys.argv[3])]):
  observation, reward, terminated, truncated, info = env.step(action)
  same.append(all(np.array_equal(observation[key], episode.observations[key][step + 1])
                  for key in observation) and reward == episode.rewards[step])
print(json.dumps({'spec': env.spec.id, 'max_steps': env.spec.max_episode_steps,
                  'same': all(same), 'steps': len(same), 'info': sorted(info)}))
'''


@pytest.fixture(name='datasets')
def fixture_datasets(tmp_path, monkeypatch):
  """A fresh Minari datasets folder, in MINARI_DATASETS_PATH."""
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(tmp_path))
  return tmp_path


@pytest.mark.slow
def test_the_demos_command_records_expert_episodes_that_a_fresh_process_replays(datasets,
                                                                                capsys):
  assert cli.main(['demos', 'pick_place', '--episodes', str(EPISODES), '--seed', str(SEED),
                   '--out', DATASET_ID]) == 0
  dataset = minari.load_dataset(DATASET_ID)
  episodes = list(dataset.iterate_episodes())
  steps = sum(len(episode) for episode in episodes)
  path = datasets / DATASET_ID
  assert capsys.readouterr().out == (
      f'{EPISODES} episodes, {steps} steps, {EPISODES} successes recorded in Minari dataset'
      f" {DATASET_ID} at {path} (action 'ee_delta')\n")
  assert path.is_dir() and dataset.total_episodes == EPISODES
  assert all(episode.infos['is_success'][-1] for episode in episodes)
  assert not any(episode.infos['is_success'][0] for episode in episodes)
  assert all(episode.terminations[-1] and not episode.truncations.any() for episode in episodes)
  kwargs = dataset.env_spec.kwargs
  assert kwargs['task_kwargs'] == {'controller': 'agent', 'randomize': True,
                                   'action': 'ee_delta'}
  assert dataset.storage.metadata['algorithm_name'] == demos.ALGORITHM
  assert not np.array_equal(episodes[0].observations['goal_xy'][0],
                            episodes[1].observations['goal_xy'][0])
  phases = [phase.decode() for phase in episodes[0].infos['expert_phase']]  # HDF5 keeps bytes
  assert phases[0] == '' and set(phases[1:]) <= set(experts.PICK_PLACE_PHASES)
  assert {'approach', 'descend', 'close', 'lift', 'carry', 'lower', 'open'} <= set(phases)
  result = subprocess.run([sys.executable, '-c', REPLAY, DATASET_ID, str(SEED),
                           str(ACTION_STEPS)], capture_output=True, text=True, timeout=120,
                          check=True, cwd='/')
  assert json.loads(result.stdout) == {
      'spec': 'cx4/pick_place-v0', 'max_steps': round(time_limits.AGENT_TIME_LIMIT / 0.02),
      'same': True, 'steps': ACTION_STEPS,
      'info': ['failure_reason', 'goal_distance_xy', 'goal_height_error', 'is_success']}


@pytest.mark.slow
def test_a_recorded_dataset_flattens_as_every_live_form_of_the_environment(datasets):
  """Minari's dataset, recover_environment(), flatten_observation=True and dm_control's
  flat_observation give one vector for the same state; the goal-conditioned 'observation' is
  that vector less the entries that show the goal (goal_xy, object_to_goal)."""
  task_kwargs = {'controller': 'agent', 'randomize': True, 'action': 'ee_delta'}
  demos.record('pick_place', DATASET_ID, episodes=1, seed=SEED, task_kwargs=task_kwargs)
  dataset = minari.load_dataset(DATASET_ID)
  episode = next(dataset.iterate_episodes())
  first = {key: values[0] for key, values in episode.observations.items()}
  recorded = gymnasium.spaces.flatten(dataset.observation_space, first)
  recovered = dataset.recover_environment()
  live = [gymnasium.spaces.flatten(recovered.observation_space, recovered.reset(seed=SEED)[0]),
          cx4_gym.make_gym_env('pick_place', task_kwargs,
                               flatten_observation=True).reset(seed=SEED)[0],
          suite.load('cx4', 'pick_place', task_kwargs={**task_kwargs, 'random': SEED},
                     environment_kwargs={'flat_observation': True}).reset().observation[
                         'observations']]
  for vector in live:
    np.testing.assert_array_equal(vector, recorded)
  goal_conditioned = cx4_gym.make_gym_env('pick_place', task_kwargs, goal_conditioned=True)
  without_goal = np.concatenate([np.ravel(value) for key, value in first.items()
                                 if key not in ('goal_xy', 'object_to_goal')])
  np.testing.assert_array_equal(goal_conditioned.reset(seed=SEED)[0]['observation'],
                                without_goal)


def test_record_returns_what_it_wrote_with_the_metadata_given(datasets):
  with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter('always')
    recording = demos.record('reach', 'reach-expert-v1', episodes=EPISODES,
                             task_kwargs={'reward': 'sparse'}, author='A. Author',
                             code_permalink='https://example.org/cx4_suite')
  assert [str(warning.message) for warning in caught
          if issubclass(warning.category, UserWarning)] == []
  dataset = minari.load_dataset('reach-expert-v1')
  assert recording == demos.Recording('reach-expert-v1', str(datasets / 'reach-expert-v1'),
                                      EPISODES, dataset.total_steps, EPISODES, 'ee_delta')
  metadata = dataset.storage.metadata
  assert metadata['author'] == {'A. Author'}
  assert metadata['code_permalink'] == 'https://example.org/cx4_suite'
  assert metadata['requirements'][0].startswith('cx4_suite[gym]==')
  assert dataset.env_spec.kwargs['task_kwargs'] == {'action': 'ee_delta', 'reward': 'sparse'}
  assert [episode.id for episode in dataset.iterate_episodes()] == [0, 1]


@pytest.mark.parametrize('arguments, message', [
    (['nope', '--out', 'cx4/nope/expert-v0'], "task 'nope' does not exist"),
    (['move', '--out', 'cx4/move/expert-v0'], "task 'move' with task_kwargs {} is scripted"),
    (['pick_place', '--set', "controller='scripted'", '--out', DATASET_ID], 'is scripted'),
    (['hold', '--out', 'cx4/hold/expert-v0'], 'Hold has no expert policy'),
    (['reach', '--out', 'cx4/reach/expert'], 'dataset_id must be a Minari dataset id,'
                                              r' \(namespace/\)name-vVERSION'),
    (['reach', '--set', 'v_max=9.0', '--out', DATASET_ID], "task 'reach' has no parameter"),
])
def test_the_demos_command_refuses_in_one_line(datasets, capsys, arguments, message):
  assert cli.main(['demos'] + arguments) == cli.EXIT_ERROR
  error = capsys.readouterr().err
  assert error.count('\n') == 1 and error.startswith('cx4-suite: error: ')
  assert re.search(message, error)
  assert list(datasets.iterdir()) == []


def test_an_existing_dataset_is_refused_before_recording(datasets):
  demos.record('reach', 'cx4/reach/expert-v0', task_kwargs={'time_limit': 0.5})
  before = sorted(datasets.rglob('*'))
  with pytest.raises(errors.InvalidParameterError, match='already exists'):
    demos.record('reach', 'cx4/reach/expert-v0')
  assert sorted(datasets.rglob('*')) == before


def test_a_missing_minari_is_a_missing_extra(datasets, monkeypatch):
  monkeypatch.setitem(sys.modules, 'minari', None)
  with pytest.raises(errors.MissingExtraError, match=r"minari is missing.*cx4_suite\[demos\]"):
    demos.record('reach', 'cx4/reach/expert-v0')
  assert cli.main(['demos', 'reach', '--out', 'cx4/reach/expert-v0']) == cli.EXIT_ERROR
  assert list(datasets.iterdir()) == []


def test_bad_task_kwargs_and_episodes_are_refused(datasets):
  with pytest.raises(errors.InvalidParameterError, match='task_kwargs must be None or a dict'):
    demos.record('reach', 'cx4/reach/expert-v0', task_kwargs=[('reward', 'sparse')])
  with pytest.raises(errors.InvalidParameterError, match='episodes must be an integer >= 1'):
    demos.record('reach', 'cx4/reach/expert-v0', episodes=0)
  with pytest.raises(errors.InvalidParameterError, match='time_limit must be a finite number'):
    demos.record('pick_place', DATASET_ID, task_kwargs=dict(conftest.FAST_PICK_PLACE,
                                                             time_limit=-1.0))
  assert list(datasets.iterdir()) == []


def test_action_noise_records_the_experts_own_action_beside_the_noisy_one(datasets):
  """DART: the environment is given the expert's action plus noise, and the infos keep the
  expert's action at every step, the label a clone learns from."""
  clean = demos.record('reach', 'cx4/reach/clean-v0', seed=SEED, task_kwargs={'time_limit': 0.5})
  noisy = demos.record('reach', 'cx4/reach/noisy-v0', seed=SEED, action_noise=0.3,
                       task_kwargs={'time_limit': 0.5})
  assert clean.steps == noisy.steps == 25
  clean_episode = next(minari.load_dataset('cx4/reach/clean-v0').iterate_episodes())
  noisy_episode = next(minari.load_dataset('cx4/reach/noisy-v0').iterate_episodes())
  np.testing.assert_array_equal(clean_episode.infos['expert_action'][1:], clean_episode.actions)
  labels = noisy_episode.infos['expert_action'][1:]
  assert not np.allclose(labels, noisy_episode.actions)
  assert np.all(np.abs(noisy_episode.actions) <= 1.0)
  np.testing.assert_array_equal(noisy_episode.infos['expert_action'][0], np.zeros(5))
  with pytest.raises(errors.InvalidParameterError, match='action_noise'):
    demos.record('reach', 'cx4/reach/loud-v0', action_noise=2.0)
