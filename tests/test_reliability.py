"""Episodes stay independent: resets replay fresh episodes bit for bit; environments share nothing.

The default scripted episodes are pinned bit for bit: a change to what a task
does with good input shows here (the digests are of this machine's build of
MuJoCo and numpy; a new model or engine needs them recomputed, on purpose).
"""

import hashlib

import numpy as np
import pytest

from cx4_suite import suite

NO_ACTION = np.zeros(0)
# SHA-256 of qpos after the reset and after every step of each default scripted episode.
PINNED_EPISODES = {
    'pick_place': '118b984c96c0990d26df72ac2fbfd8fb8123b20f1c6006d066d733110eb0e6a5',
    'pick_place_friction': 'b905feadfc7b8f914c77307c7eb9e36ac0249b28fb5353600a3eb64a622f9268',
    'stack': 'ad11639359cf31b2ca0fee3c3127fa4e85058ba7419a878c6d5ce09cd1cc00a9',
    'track': '27baeeff5d7003a9e8c2df371d02ead7553f4ff80c8c502ec0da4455ec4d5ca4',
    'move': '4fa0432e8efc4663d0d1d581e305aa760376e20e9ce9a28259ed7ff877775b70',
}


def _episode(env):
  """Runs one episode; returns every observation and reward."""
  time_step = env.reset()
  observations = [time_step.observation]
  rewards = []
  while not time_step.last():
    time_step = env.step(NO_ACTION)
    observations.append(time_step.observation)
    rewards.append(time_step.reward)
  return observations, rewards, env.task.episode_metrics(env.physics)


def _assert_identical(first, second):
  observations_a, rewards_a, metrics_a = first
  observations_b, rewards_b, metrics_b = second
  assert rewards_a == rewards_b
  assert metrics_a == metrics_b
  assert len(observations_a) == len(observations_b)
  for a, b in zip(observations_a, observations_b):
    for name in a:
      np.testing.assert_array_equal(a[name], b[name], err_msg=name)


@pytest.mark.slow
def test_five_episodes_in_one_env_equal_five_fresh_envs():
  used = suite.load('cx4', 'pick_place', task_kwargs={'random': 11})
  reused = [_episode(used) for _ in range(5)]
  for episode in reused:
    _assert_identical(episode, _episode(suite.load('cx4', 'pick_place',
                                                   task_kwargs={'random': 11})))


def test_two_environments_in_one_process_share_nothing():
  first = suite.load('cx4', 'pick_place')
  second = suite.load('cx4', 'pick_place', task_kwargs={'kp': 1600})
  assert first.physics.model.ptr is not second.physics.model.ptr
  first.reset()
  second.reset()
  while first.task.state != 'LIFT':
    first.step(NO_ACTION)
  assert first.physics.weld_active() and not second.physics.weld_active()
  assert not np.array_equal(first.physics.model.eq_data[0], second.physics.model.eq_data[0])
  assert second.physics.model.actuator_gainprm[0, 0] == 1600
  assert first.physics.model.actuator_gainprm[0, 0] == 3200


def test_reset_of_a_move_task_replays_it():
  env = suite.load('cx4', 'move_step')
  _assert_identical(_episode(env), _episode(env))


@pytest.mark.parametrize('task', sorted(PINNED_EPISODES))
def test_the_default_scripted_episodes_are_what_they_were_bit_for_bit(task):
  env = suite.load('cx4', task)
  digest = hashlib.sha256()
  time_step = env.reset()
  digest.update(env.physics.data.qpos.tobytes())
  while not time_step.last():
    time_step = env.step(NO_ACTION)
    digest.update(env.physics.data.qpos.tobytes())
  assert env.task.success(env.physics)
  assert digest.hexdigest() == PINNED_EPISODES[task]
