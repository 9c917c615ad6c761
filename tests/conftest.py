"""Shared fixtures and helpers: physics of the base scene and of the chapter's 21.5
composition, the home pose, the joint action that holds it, and the default scripted
pick_place episode, run once for the tests that only read it."""

import os
import typing

os.environ.setdefault('MUJOCO_GL', 'egl')

import mujoco  # pylint: disable=wrong-import-position
import numpy as np  # pylint: disable=wrong-import-position
import pytest  # pylint: disable=wrong-import-position

from cx4_suite import composers  # pylint: disable=wrong-import-position
from cx4_suite import evaluation  # pylint: disable=wrong-import-position
from cx4_suite import model  # pylint: disable=wrong-import-position
from cx4_suite import physics as physics_lib  # pylint: disable=wrong-import-position
from cx4_suite import suite  # pylint: disable=wrong-import-position


@pytest.fixture
def base_physics():
  return physics_lib.build_physics()


@pytest.fixture
def chapter_physics():
  return physics_lib.build_physics(composers.chapter_pick_place())


HOME_POSE = (0.0, 0.52, 0.26, 0.0, 0.79, 0.0)  # rad, the chapter's start pose: the home keyframe


def home_action(mj_model):
  """Returns the joint-mode action that holds the home pose with the fingers closed, for the
  actuators of `mj_model` (an `MjModel`, or dm_control's wrapper of one)."""
  ranges = mj_model.actuator_ctrlrange
  low, high = ranges[:6, 0], ranges[:6, 1]
  return np.append(2.0 * (np.array(HOME_POSE) - low) / (high - low) - 1.0, -1.0)


# For the base scene's hold task; from the compiled XML, not a `Physics`, so that importing
# the tests runs none of cx4_suite's per-step code (a mutation run forces all of it to fail).
HOME_ACTION = home_action(mujoco.MjModel.from_xml_path(model.xml_path()))

# A quick scripted pick_place: fast motions, no dwells or settling; 111 control steps, a success.
FAST_PICK_PLACE = {'v_max': 0.5, 'a_max': 5.0, 'dwell': 0.0, 'grip_time': 0.1, 'settle_time': 0.0,
                   'time_limit': 3.0}
FAST_STEPS = 111


def settings(kwargs):
  """Returns `kwargs` as the CLI's --set arguments."""
  return [item for key, value in kwargs.items() for item in ('--set', f'{key}={value!r}')]


class DefaultEpisode(typing.NamedTuple):
  """The default scripted pick_place episode: its environment after the episode,
  `run_episode`'s result, and (state, weld on, object position) after every control step."""
  env: object
  result: evaluation.EpisodeResult
  trace: list


@pytest.fixture(scope='session')
def default_pick_place():
  """The default scripted pick_place episode (`random=0`: the default scene draws nothing),
  run once for every test that only reads it."""
  env = suite.load('cx4', 'pick_place', task_kwargs={'random': 0})
  trace = []
  step = env.step

  def traced_step(action):
    time_step = step(action)
    trace.append((env.task.state, env.physics.weld_active(), env.physics.object_position()))
    return time_step

  env.step = traced_step
  return DefaultEpisode(env, evaluation.run_episode(env), trace)


def pytest_collection_modifyitems(config, items):
  """On an xdist worker, puts the modules that hold a `slow` test first, the larger first,
  each module's tests in their own order: `--dist loadscope --no-loadscope-reorder` then
  hands the long modules out first, so that no worker is left to finish a long module alone
  (as a one-test module such as test_packaging.py, last in xdist's own order, was).

  Runs before `-m` deselects, so `make test-fast` orders its modules the same way."""
  if not hasattr(config, 'workerinput'):
    return
  modules = {}
  for item in items:
    count, slow = modules.get(item.path, (0, False))
    modules[item.path] = (count + 1, slow or item.get_closest_marker('slow') is not None)
  items.sort(key=lambda item: (not modules[item.path][1], -modules[item.path][0]))
