"""Episodes stay independent: resets replay fresh episodes bit for bit; environments share nothing.

The default scripted episodes are pinned, to a micrometre and a microradian at
their end: a change to what a task does with good input shows here (a change
made on purpose, to the model or the controller, needs them recomputed).
"""

import numpy as np
import pytest

from cx4_suite import suite

NO_ACTION = np.zeros(0)
# Control steps, and the arm's, the fingers' and the object's final qpos, of each default
# scripted episode (to 1e-7; 1e-6 allows for another machine's rounding).
PINNED_EPISODES = {
    'pick_place': (913, [0.4638242, 0.4634656, 0.72264, 2.59e-05, 0.3848021, 0.4636133, 0.012, 0.012, 0.1800408, 1.59e-05, 0.0073922, 1.0, -0.0, -0.0, 0.0001854]),
    'pick_place_friction': (924, [0.4638075, 0.4604645, 0.727532, -0.0008083, 0.381787, 0.4645009, 0.012, 0.012, 0.1800294, -0.0002126, 0.0228922, 1.0, 0.0, -0.0, 0.0002221]),
    'stack': (899, [0.4638517, 0.3434487, 0.8972667, -0.0004355, 0.3280042, 0.4640733, 0.012, 0.012, 0.1799103, -4.77e-05, 0.0322397, 1.0, 3.5e-06, -6.5e-06, 0.0001865]),
    'track': (279, [0.0, 0.4704088, 1.2936568, 0.0, 1.0517979, 0.0, 0.0, 0.0, 0.18, 0.3, 0.0198922, 1.0, 0.0, 0.0, -0.0]),
    'move': (341, [-0.3934929, -0.1430473, 1.7070683, -0.0828747, 0.5520893, 0.0, 0.0, 0.0, 0.18, 0.3, 0.0198922, 1.0, -0.0, -0.0, -0.0]),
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


@pytest.mark.slow
@pytest.mark.golden
@pytest.mark.parametrize('task', sorted(PINNED_EPISODES))
def test_the_default_scripted_episodes_are_what_they_were(task):
  env = suite.load('cx4', task)
  time_step, steps = env.reset(), 0
  while not time_step.last():
    time_step = env.step(NO_ACTION)
    steps += 1
  assert env.task.success(env.physics)
  pinned_steps, pinned_qpos = PINNED_EPISODES[task]
  assert steps == pinned_steps
  np.testing.assert_allclose(env.physics.data.qpos[:15], pinned_qpos, rtol=0, atol=1e-6)


@pytest.mark.parametrize('task', [name for _, name in suite.ALL_TASKS])
def test_metrics_asked_for_before_the_first_episode_are_metrics_not_an_error(task):
  env = suite.load('cx4', task)
  metrics = env.task.episode_metrics(env.physics)
  assert isinstance(metrics['success'], bool)
