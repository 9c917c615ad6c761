"""The tasks as Gymnasium environments through Shimmy: env_checker, spaces, ids, episode ends."""

import subprocess
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip('gymnasium')
pytest.importorskip('shimmy')

# pylint: disable=wrong-import-position
from gymnasium.utils import env_checker

from cx4_suite import gym as cx4_gym
from cx4_suite import model
from cx4_suite import suite
import conftest  # pylint: disable=wrong-import-order

SHORT = 0.5  # s
SHORT_STEPS = 25  # control steps in SHORT
HOLD_ACTION = conftest.HOME_ACTION  # the home pose, fingers closed
HOLD_OBSERVATIONS = {'joint_positions': 8, 'joint_velocities': 8, 'end_effector_position': 3}
# The checker's expected advice: dm_control observations are unbounded, actions are joint
# ranges, and the flattened environment is checked through its wrapper on purpose.
pytestmark = [pytest.mark.filterwarnings('ignore:.*infinity:UserWarning'),
              pytest.mark.filterwarnings('ignore:.*symmetric and normalized space:UserWarning'),
              pytest.mark.filterwarnings('ignore:.*different from the unwrapped:UserWarning')]


@pytest.mark.parametrize('task_name, task_kwargs', [
    ('pick_place', conftest.FAST_PICK_PLACE),
    ('pick_place', {'time_limit': SHORT, 'controller': 'agent'}),
    ('hold', {'time_limit': SHORT}),
    ('track', {}),
    ('move', {}),
])
@pytest.mark.parametrize('flatten', [False, True])
def test_every_kind_of_task_passes_the_env_checker(task_name, task_kwargs, flatten):
  env = cx4_gym.make_gym_env(task_name, task_kwargs, flatten_observation=flatten)
  env_checker.check_env(env, skip_render_check=True)
  assert isinstance(env.observation_space,
                    gymnasium.spaces.Box if flatten else gymnasium.spaces.Dict)


def test_scripted_task_has_an_empty_action_space_and_steps_with_an_empty_action():
  env = cx4_gym.make_gym_env('pick_place', conftest.FAST_PICK_PLACE)
  assert env.action_space.shape == (0,)
  env.reset(seed=0)
  steps, truncated, terminated = 0, False, False
  while not (truncated or terminated):
    _, reward, terminated, truncated, _ = env.step(np.zeros(0))
    steps += 1
  assert (steps, truncated, terminated) == (conftest.FAST_STEPS, False, True)
  assert 0.0 <= reward <= 1.0


def test_agent_spaces_follow_the_dm_control_specs():
  env = cx4_gym.make_gym_env('hold', {'time_limit': SHORT})
  dm_env = suite.load('cx4', 'hold', task_kwargs={'time_limit': SHORT})
  spec = dm_env.action_spec()
  np.testing.assert_array_equal(env.action_space.low, spec.minimum)
  np.testing.assert_array_equal(env.action_space.high, spec.maximum)
  assert {key: space.shape for key, space in env.observation_space.items()} == {
      key: (size,) for key, size in HOLD_OBSERVATIONS.items()}
  flat = cx4_gym.make_gym_env('hold', {'time_limit': SHORT}, flatten_observation=True)
  assert flat.observation_space.shape == (sum(HOLD_OBSERVATIONS.values()),)


def test_observations_match_dm_control_and_reset_seeds_are_reproducible():
  env = cx4_gym.make_gym_env('hold', {'time_limit': SHORT})
  observation, _ = env.reset(seed=4)
  dm_env = suite.load('cx4', 'hold', task_kwargs={'time_limit': SHORT, 'random': 4})
  expected = dm_env.reset().observation
  for key, value in expected.items():
    np.testing.assert_array_equal(observation[key], value)
  first = [env.step(HOLD_ACTION)[0]['joint_positions'] for _ in range(3)]
  env.reset(seed=4)
  again = [env.step(HOLD_ACTION)[0]['joint_positions'] for _ in range(3)]
  np.testing.assert_array_equal(first, again)


def test_registered_ids_make_environments_that_truncate_at_the_time_limit():
  ids = cx4_gym.register_gym_envs()
  assert ids == [f'cx4/{name}-v0' for name in suite.SUITE.keys()]
  assert cx4_gym.register_gym_envs() == ids
  env = gymnasium.make('cx4/hold-v0', task_kwargs={'time_limit': SHORT})
  env.reset(seed=0)
  outcomes = [env.step(HOLD_ACTION)[2:4] for _ in range(SHORT_STEPS)]
  assert outcomes[-1] == (False, True)
  assert not any(any(outcome) for outcome in outcomes[:-1])
  env.close()


def test_bad_task_kwargs_raise_the_task_error():
  with pytest.raises(ValueError, match=r'v_max must be a finite number in \[0.01, 2\]'):
    cx4_gym.make_gym_env('pick_place', {'v_max': 9.0})


def test_importing_registers_nothing():
  code = ('import gymnasium, dm_control.suite, cx4_suite, cx4_suite.gym;'
          ' print(any(i.startswith("cx4/") for i in gymnasium.registry),'
          ' "cx4" in dm_control.suite._DOMAINS)')
  result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60, check=True, cwd='/')
  assert result.stdout.split() == ['False', 'False']
