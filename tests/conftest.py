"""Shared fixtures and helpers: physics of the base scene and of the chapter's 21.5
composition, the home pose, and the joint action that holds it."""

import os

os.environ.setdefault('MUJOCO_GL', 'egl')

import numpy as np  # pylint: disable=wrong-import-position
import pytest  # pylint: disable=wrong-import-position

from cx4_suite import composers  # pylint: disable=wrong-import-position
from cx4_suite import physics as physics_lib  # pylint: disable=wrong-import-position


@pytest.fixture
def base_physics():
  return physics_lib.build_physics()


@pytest.fixture
def chapter_physics():
  return physics_lib.build_physics(composers.chapter_pick_place())


HOME_POSE = (0.0, 0.52, 0.26, 0.0, 0.79, 0.0)  # rad, the chapter's start pose: the home keyframe


def home_action(physics):
  """Returns the joint-mode action that holds the home pose with the fingers closed."""
  ranges = physics.model.actuator_ctrlrange
  low, high = ranges[:6, 0], ranges[:6, 1]
  return np.append(2.0 * (np.array(HOME_POSE) - low) / (high - low) - 1.0, -1.0)


HOME_ACTION = home_action(physics_lib.build_physics())  # for the base scene's hold task

# A quick scripted pick_place: fast motions, no dwells or settling; 111 control steps, a success.
FAST_PICK_PLACE = {'v_max': 0.5, 'a_max': 5.0, 'dwell': 0.0, 'grip_time': 0.1, 'settle_time': 0.0,
                   'time_limit': 3.0}
FAST_STEPS = 111


def settings(kwargs):
  """Returns `kwargs` as the CLI's --set arguments."""
  return [item for key, value in kwargs.items() for item in ('--set', f'{key}={value!r}')]
