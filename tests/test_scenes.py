"""Randomised scenes: every draw inside the documented ring sector, far enough apart, and the
same for the same seed."""

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import suite
from cx4_suite.tasks import scenes

BASE = np.array(model.BASE_XY)  # the base axis on the floor (m)


def _in_sector(xy):
  radius = np.linalg.norm(xy - BASE)
  angle = np.arctan2(xy[1] - BASE[1], BASE[0] - xy[0])
  return (scenes.SCENE_RADIUS[0] - 1e-12 <= radius <= scenes.SCENE_RADIUS[1] + 1e-12
          and abs(angle) <= scenes.SCENE_ANGLE + 1e-12)


def test_random_scenes_stay_in_the_documented_region():
  random = np.random.RandomState(0)
  for _ in range(200):
    starts, ends = scenes.sample_layout(random, ('target_object',), ('goal_position',),
                                        scenes.MIN_SEPARATION)
    (object_xy, yaw), goal_xy = starts['target_object'], ends['goal_position']
    assert _in_sector(object_xy) and _in_sector(goal_xy)
    assert abs(yaw) <= scenes.SCENE_YAW
    assert np.linalg.norm(goal_xy - object_xy) >= scenes.MIN_SEPARATION


def test_a_layout_keeps_every_two_points_apart_inside_the_region():
  random = np.random.RandomState(1)
  for _ in range(20):
    starts, ends = scenes.sample_layout(random, ('a', 'b'), ('x', 'y'), 0.1)
    points = [xy for xy, _ in starts.values()] + list(ends.values())
    assert all(_in_sector(point) for point in points)
    assert all(np.linalg.norm(p - q) >= 0.1 for i, p in enumerate(points) for q in points[:i])
    assert all(abs(yaw) <= scenes.SCENE_YAW for _, yaw in starts.values())


@pytest.mark.slow
def test_a_layout_that_cannot_fit_is_refused_by_its_counts_and_separation():
  with pytest.raises(errors.InvalidParameterError, match='3 objects and 3 goals cannot be laid'
                     ' out 0.2 m apart'):
    scenes.sample_layout(np.random.RandomState(0), ('a', 'b', 'c'), ('x', 'y', 'z'), 0.2)


def test_the_region_points_include_its_corners():
  points = scenes.scene_points()
  assert all(_in_sector(point) for point in points)
  for corner in scenes.scene_corners():
    assert min(np.linalg.norm(point - corner) for point in points) < 1e-12


def _scene(env):
  env.reset()
  physics = env.physics
  return physics.object_position(), physics.object_quaternion(), physics.goal_position()


def test_same_seed_gives_the_same_scene_and_seeds_differ():
  first = _scene(suite.load('cx4', 'pick_place', task_kwargs={'randomize': True, 'random': 3}))
  again = _scene(suite.load('cx4', 'pick_place', task_kwargs={'randomize': True, 'random': 3}))
  other = _scene(suite.load('cx4', 'pick_place', task_kwargs={'randomize': True, 'random': 4}))
  for a, b in zip(first, again):
    np.testing.assert_array_equal(a, b)
  assert not np.allclose(first[0], other[0]) and not np.allclose(first[2], other[2])


def test_unrandomised_scene_ignores_the_seed():
  first = _scene(suite.load('cx4', 'pick_place', task_kwargs={'random': 1}))
  second = _scene(suite.load('cx4', 'pick_place', task_kwargs={'random': 2}))
  for a, b in zip(first, second):
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize('separation', [0.2, 0.3])
def test_the_separation_holds_for_one_placement_too(separation):
  from cx4_suite import plans  # pylint: disable=import-outside-toplevel
  from cx4_suite.tasks import pick_place  # pylint: disable=import-outside-toplevel
  env = pick_place.plan_task(plans.pick() + plans.place(), randomize=True,
                             separation=separation, random=0)
  for _ in range(15):
    env.reset()
    apart = np.linalg.norm(env.physics.object_position()[:2] - env.physics.goal_position()[:2])
    assert apart >= separation


def test_a_tight_layout_is_drawn_with_every_point_apart():
  """Six things 0.1 m apart nearly fill the region: each layout is drawn point by point."""
  random = np.random.RandomState(0)
  for _ in range(10):
    starts, ends = scenes.sample_layout(random, ('a', 'b', 'c'), ('x', 'y', 'z'), 0.1)
    points = [xy for xy, _ in starts.values()] + list(ends.values())
    assert all(_in_sector(point) for point in points)
    assert all(np.linalg.norm(p - q) >= 0.1 for i, p in enumerate(points) for q in points[:i])
