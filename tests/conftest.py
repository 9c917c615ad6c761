"""Shared fixtures: physics of the base scene and of the chapter's 21.5 composition."""

import os

os.environ.setdefault('MUJOCO_GL', 'egl')

import pytest  # pylint: disable=wrong-import-position

from cx4_suite import composers  # pylint: disable=wrong-import-position
from cx4_suite import physics as physics_lib  # pylint: disable=wrong-import-position


@pytest.fixture
def base_physics():
  return physics_lib.build_physics()


@pytest.fixture
def chapter_physics():
  return physics_lib.build_physics(composers.chapter_pick_place())
