"""The learning recipes' demo data (benchmarks/demo_data.py): the demos they train on are
flattened as the live environment's observations are when a learned policy acts, their
labels are the expert's own actions, and their transitions chain (no torch needed)."""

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
import demo_data  # pylint: disable=wrong-import-order
import learning  # pylint: disable=wrong-import-order

TASK = 'reach'
TASK_KWARGS = {'action': 'ee_delta'}
EPISODES = 2


@pytest.mark.slow
def test_demo_rows_are_the_live_observations_flattened_as_the_clone_sees_them(tmp_path,
                                                                             monkeypatch):
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(tmp_path))
  task_kwargs = TASK_KWARGS
  assert [r.task_kwargs for r in learning.CLONE_RECIPES if r.task == TASK] == [task_kwargs]
  demos.record(TASK, 'cx4/reach/test-v0', episodes=EPISODES, seed=0, task_kwargs=task_kwargs)
  dataset = minari.load_dataset('cx4/reach/test-v0')
  env = dataset.recover_environment()
  rows = demo_data.transitions(dataset, env.observation_space)
  observations, actions, indices = rows.observations, rows.labels, rows.episodes

  live = cx4_gym.make_gym_env(TASK, task_kwargs)
  expert = cx4_gym.expert_policy(live)
  seen = []  # what the clone's policy is given, through learning.flat_policy

  def act(flat_observation):
    seen.append(flat_observation)
    return expert(None)

  policy = demo_data.flat_policy(live, act)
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
  # Each row's next observation is the next row's observation, within an episode; an expert
  # reach ends on success (terminated), so each episode's last row is done.
  within = indices[1:] == indices[:-1]
  np.testing.assert_array_equal(rows.next_observations[:-1][within], observations[1:][within])
  assert rows.dones.sum() == EPISODES and rows.dones[-1] == 1.0
  assert np.all(rows.rewards[rows.dones == 1.0] == 0.0)  # success pays 0 with termination
  assert np.all(rows.rewards[rows.dones == 0.0] < 0.0)


def test_under_action_noise_the_clone_learns_the_experts_own_actions(tmp_path, monkeypatch):
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(tmp_path))
  demos.record(TASK, 'cx4/reach/noisy-v0', episodes=EPISODES, seed=0, action_noise=0.3,
               task_kwargs={**TASK_KWARGS, 'time_limit': 0.5})
  dataset = minari.load_dataset('cx4/reach/noisy-v0')
  env = dataset.recover_environment()
  rows = demo_data.transitions(dataset, env.observation_space)
  actions = rows.labels
  episodes = list(dataset.iterate_episodes())
  labels = np.concatenate([episode.infos['expert_action'][1:] for episode in episodes])
  given = np.concatenate([episode.actions for episode in episodes])
  np.testing.assert_array_equal(actions, labels)
  np.testing.assert_array_equal(rows.actions, given)
  assert not np.allclose(actions, given)
