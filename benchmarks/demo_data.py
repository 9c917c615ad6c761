"""Expert demos for the learning recipes: recorded with `cx4_suite.demos.record` as a Minari
dataset, read back as flat transitions.

Observations are flattened by `gymnasium.spaces.flatten` with the dataset's recovered
environment's observation space, the flattening the live environment's observations get
when a learned policy acts (`flat_policy`), so demo rows and live observations are one
vector (tests/test_learning.py checks it).
"""

import os
import time
import typing

import gymnasium
import numpy as np
from cx4_suite import demos


class Transitions(typing.NamedTuple):
  """Demo steps as flat arrays, one row a step, in episode order."""
  observations: np.ndarray  # what the action answered
  actions: np.ndarray  # what the environment was given (the expert's, plus DART noise)
  labels: np.ndarray  # the expert's own actions (its `expert_action` infos): what is cloned
  rewards: np.ndarray
  next_observations: np.ndarray
  dones: np.ndarray  # 1 where the episode terminated (not where it was truncated)
  episodes: np.ndarray  # the episode of each row, 0 .. n-1


class Recording(typing.NamedTuple):
  """Demos recorded for a recipe."""
  transitions: Transitions
  env: gymnasium.Env  # the dataset's recovered environment
  episodes: int
  successes: int
  seconds: float  # to record them


def transitions(dataset, space):
  """Returns the `Transitions` of a Minari dataset of cx4 demos, observations flattened with
  `space`. A step's label is the expert's own action (`infos['expert_action']`, whose first
  entry is the reset's), else the action recorded."""
  rows = {name: [] for name in Transitions._fields}
  for index, episode in enumerate(dataset.iterate_episodes()):
    flat = np.stack([gymnasium.spaces.flatten(
        space, {key: episode.observations[key][step] for key in space.spaces})
                     for step in range(len(episode) + 1)])
    labels = episode.infos.get('expert_action') if isinstance(episode.infos, dict) else None
    rows['observations'].append(flat[:-1])
    rows['next_observations'].append(flat[1:])
    rows['actions'].append(np.asarray(episode.actions, dtype=float))
    rows['labels'].append(np.asarray(episode.actions if labels is None else labels[1:],
                                     dtype=float))
    rows['rewards'].append(np.asarray(episode.rewards, dtype=float))
    rows['dones'].append(np.asarray(episode.terminations, dtype=float))
    rows['episodes'].append(np.full(len(episode), index))
  return Transitions(**{name: np.concatenate(value) for name, value in rows.items()})


def record(task, task_kwargs, episodes, noise, folder):
  """Records `episodes` expert demos of `task` (seeds 0 .. episodes-1, DART action `noise`)
  into the Minari folder `folder`; returns the `Recording`."""
  import minari  # pylint: disable=import-outside-toplevel
  os.environ['MINARI_DATASETS_PATH'] = str(folder)
  dataset_id = f'cx4/{task}/learning-{episodes}-v0'
  start = time.perf_counter()
  recorded = demos.record(task, dataset_id, episodes=episodes, seed=0, task_kwargs=task_kwargs,
                          action_noise=noise)
  seconds = time.perf_counter() - start
  dataset = minari.load_dataset(dataset_id)
  env = dataset.recover_environment()
  return Recording(transitions(dataset, env.observation_space), env, episodes,
                   recorded.successes, seconds)


def flat_policy(env, act):
  """Returns `policy(observation)` for `env` that calls `act` on the flattened observation."""
  return lambda observation: act(gymnasium.spaces.flatten(env.observation_space, observation))
