"""benchmarks/learning.py's behaviour-cloning data: the demos it trains on are flattened as the
live environment's observations are when the clone acts (no torch needed)."""

import pathlib
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip('gymnasium')
minari = pytest.importorskip('minari')

# pylint: disable=wrong-import-position
from cx4_suite import demos
from cx4_suite import gym as cx4_gym

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / 'benchmarks'))
import learning  # pylint: disable=wrong-import-order

TASK = 'reach'
EPISODES = 2


def test_demo_rows_are_the_live_observations_flattened_as_the_clone_sees_them(tmp_path,
                                                                             monkeypatch):
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(tmp_path))
  task_kwargs = learning.CLONE_TASKS[TASK]
  demos.record(TASK, 'cx4/reach/test-v0', episodes=EPISODES, seed=0, task_kwargs=task_kwargs)
  dataset = minari.load_dataset('cx4/reach/test-v0')
  env = dataset.recover_environment()
  observations, actions, indices = learning.demo_arrays(dataset, env.observation_space)

  live = cx4_gym.make_gym_env(TASK, task_kwargs)
  expert = cx4_gym.expert_policy(live)
  seen = []  # what the clone's policy is given, through learning.flat_policy

  def act(flat_observation):
    seen.append(flat_observation)
    return expert(None)

  policy = learning.flat_policy(live, act)
  expected_actions = []
  for seed in range(EPISODES):
    observation, _ = live.reset(seed=seed)
    done = False
    while not done:
      action = policy(observation)
      expected_actions.append(action)
      observation, _, terminated, truncated, _ = live.step(action)
      done = terminated or truncated

  assert observations.shape == (len(seen), gymnasium.spaces.flatdim(live.observation_space))
  np.testing.assert_array_equal(observations, np.stack(seen))
  np.testing.assert_array_equal(actions, np.stack(expected_actions))
  assert sorted(set(indices)) == list(range(EPISODES))
  assert np.all(np.diff(indices) >= 0)  # rows in episode order


def test_under_action_noise_the_clone_learns_the_experts_own_actions(tmp_path, monkeypatch):
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(tmp_path))
  demos.record(TASK, 'cx4/reach/noisy-v0', episodes=EPISODES, seed=0, action_noise=0.3,
               task_kwargs={**learning.CLONE_TASKS[TASK], 'time_limit': 0.5})
  dataset = minari.load_dataset('cx4/reach/noisy-v0')
  env = dataset.recover_environment()
  _, actions, _ = learning.demo_arrays(dataset, env.observation_space)
  episodes = list(dataset.iterate_episodes())
  labels = np.concatenate([episode.infos['expert_action'][1:] for episode in episodes])
  given = np.concatenate([episode.actions for episode in episodes])
  np.testing.assert_array_equal(actions, labels)
  assert not np.allclose(actions, given)
