"""The randomised scenes' region and its draws at their edges, on plain numbers and random
sources that say what they are asked: the ring sector's numbers, the order of a draw, the
region's grid and its masks, a point drawn from the grid once draws are pointless, the
refusal by its whole message, and the layouts a plan is checked through."""

import math

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.tasks import scenes


class _Recorder:
  """A random source that hands out `values` in turn and records what it is asked."""

  def __init__(self, values=(), permute=None):
    self.values = list(values)
    self.calls = []
    self._permute = permute

  def uniform(self, low, high):
    self.calls.append((low, high))
    return self.values.pop(0)

  def permutation(self, indices):
    self.calls.append(('permutation', len(indices)))
    return indices if self._permute is None else self._permute(indices)


def _polar(xy):
  """Returns (radius, angle) of floor point `xy` about the base axis (angle from -X)."""
  dx, dy = xy[0] - model.BASE_XY[0], xy[1] - model.BASE_XY[1]
  return math.hypot(dx, dy), math.atan2(dy, -dx)


def test_the_region_is_the_ring_sector_the_docstring_states():
  assert scenes.SCENE_RADIUS == (0.31, 0.36)  # m from the base axis
  assert scenes.SCENE_ANGLE == 0.8  # rad either side of -X
  assert scenes.SCENE_YAW == pytest.approx(math.pi / 4)  # rad
  assert scenes.MIN_SEPARATION == 0.15  # m


def test_a_polar_draw_is_a_radius_then_an_angle():
  random = _Recorder([0.33, 0.5])
  assert scenes.sample_polar(random) == (0.33, 0.5)
  assert random.calls == [(0.31, 0.36), (-0.8, 0.8)]
  point = scenes._sample_floor_point(_Recorder([0.33, -0.5]))  # pylint: disable=protected-access
  np.testing.assert_allclose(point, model.workspace_point(0.33, -0.5, 0.0)[:2], atol=1e-15)
  assert _polar(point) == pytest.approx((0.33, -0.5))


def test_the_corners_and_the_points_spread_over_the_region():
  corners = scenes.scene_corners()
  assert [tuple(np.round(_polar(c), 12)) for c in corners] == [
      (0.31, -0.8), (0.31, 0.0), (0.31, 0.8), (0.36, -0.8), (0.36, 0.0), (0.36, 0.8)]
  points = scenes.scene_points()
  assert len(points) == 8 * 17
  polar = np.array([_polar(p) for p in points])
  np.testing.assert_allclose(sorted(set(np.round(polar[:, 0], 12))),
                             np.linspace(0.31, 0.36, 8), atol=1e-12)
  np.testing.assert_allclose(sorted(set(np.round(polar[:, 1], 12))),
                             np.linspace(-0.8, 0.8, 17), atol=1e-12)
  np.testing.assert_allclose(scenes.scene_points(2, 3), corners, atol=1e-15)


@pytest.fixture(name='region')
def region_fixture():
  """A region of its own for each test (`scenes._region` keeps one a separation), so that
  each test makes one."""
  return scenes._Region(0.1)  # pylint: disable=protected-access


def test_the_grid_covers_the_sector_a_centimetre_apart_in_the_order_of_angle(region):
  polar = np.array([_polar(p) for p in region.grid])
  radii = sorted(set(np.round(polar[:, 0], 9)))
  np.testing.assert_allclose(radii, [0.31, 0.32, 0.33, 0.34, 0.35, 0.36], atol=1e-9)
  assert polar[:, 1].min() == pytest.approx(-0.8) and polar[:, 1].max() == pytest.approx(0.8)
  order = [(round(a, 9), round(r, 9)) for r, a in polar]
  assert order == sorted(order)  # by angle, then by radius
  for radius in radii:  # along each arc, a point every whole centimetre of its length
    arc = region.grid[np.isclose(polar[:, 0], radius)]
    assert len(arc) == math.floor(2 * 0.8 * radius / 0.01 + 1e-9) + 1
    gaps = np.linalg.norm(np.diff(arc, axis=0), axis=1)
    np.testing.assert_allclose(gaps, gaps[0])
    assert 0.0099 < gaps[0] < 0.0103  # chords of arcs a centimetre long, or a little more
  assert scenes.GRID_SPACING == 0.01


def test_the_masks_say_which_points_lie_the_separation_apart(region):
  point = region.grid[40]
  distances = np.linalg.norm(region.grid - point, axis=1)
  np.testing.assert_array_equal(region.far_from(point), distances >= 0.1)
  far = region._far  # pylint: disable=protected-access
  np.testing.assert_array_equal(far[40], distances >= 0.1)
  assert not region.far_from(point)[40]
  assert region.everywhere().all() and region.everywhere().dtype == bool
  assert len(region.everywhere()) == len(region.grid)


def test_room_is_found_greedily_in_the_order_of_angle_and_leaves_the_mask(region):
  free = region.everywhere()
  assert region.room(free, 0) and region.room(free, 1) and region.room(free, 3)
  assert free.all()  # the caller's mask is not touched
  assert not region.room(np.zeros(len(free), bool), 1)
  assert region.room(np.zeros(len(free), bool), 0)
  # Two points 0.1 m apart fit into the first and last grid points only if those are free.
  ends = np.zeros(len(free), bool)
  ends[[0, -1]] = True
  assert region.room(ends, 2)
  near = np.zeros(len(free), bool)
  near[[0, 1]] = True  # a centimetre apart
  assert region.room(near, 1) and not region.room(near, 2)


def test_a_point_is_drawn_from_the_region_while_an_eighth_of_the_grid_is_free(region):
  assert scenes.MIN_FREE == 0.125 and scenes.DRAWS_PER_POINT == 32
  free = region.everywhere()
  random = _Recorder([0.33, 0.0])
  point = region.next_point(random, [], free, 0)
  np.testing.assert_allclose(point, model.workspace_point(0.33, 0.0, 0.0)[:2])
  assert random.calls == [(0.31, 0.36), (-0.8, 0.8)]
  # A draw too near a point drawn before is drawn again.
  random = _Recorder([0.33, 0.0, 0.31, 0.8])
  point = region.next_point(random, [model.workspace_point(0.34, 0.1, 0.0)[:2]], free, 0)
  np.testing.assert_allclose(point, model.workspace_point(0.31, 0.8, 0.0)[:2])
  assert len(random.calls) == 4


def test_a_draw_is_kept_by_its_distance_in_the_plane_not_along_one_axis(region):
  """0.0999 m off in x and 0.05 m in y, a draw 0.112 m from the point before is far enough
  for a separation of 0.1 m, though nearer than that along either axis."""
  before = model.workspace_point(0.31, 0.8, 0.0)[:2]
  random = _Recorder([0.36, 0.5])
  point = region.next_point(random, [before], region.everywhere(), 0)
  np.testing.assert_allclose(point, model.workspace_point(0.36, 0.5, 0.0)[:2])
  assert max(abs(point - before)) < 0.1 <= math.dist(point, before)


def test_a_draw_that_leaves_no_room_for_the_rest_is_drawn_again(region):
  """Free are the grid points within 9 cm of a first draw (a third of the grid): it leaves
  none 0.1 m from it for one more point; a second draw 0.26 m away leaves them all."""
  first = model.workspace_point(0.33, 0.0, 0.0)[:2]
  free = np.sum((region.grid - first) ** 2, axis=1) < 0.09 ** 2
  assert np.count_nonzero(free) >= len(free) / 8  # drawn, not taken from the grid
  random = _Recorder([0.33, 0.0, 0.33, 0.8])
  point = region.next_point(random, [], free, 1)
  np.testing.assert_allclose(point, model.workspace_point(0.33, 0.8, 0.0)[:2])
  assert not random.values


def test_no_count_of_the_grids_325_points_is_exactly_an_eighth_of_it(region):
  assert len(region.grid) == 325 and 325 * scenes.MIN_FREE == 40.625


def _exactly_squared(distance_squared):
  """Returns a separation whose square is `distance_squared` exactly, as the masks compare."""
  separation = math.sqrt(distance_squared)
  while separation * separation != distance_squared:
    separation = math.nextafter(separation, 1.0 if separation ** 2 < distance_squared else 0.0)
  return separation


def test_points_exactly_the_separation_apart_are_far_enough():
  """Two neighbouring grid points and two draws, each pair exactly the separation apart."""
  grid = scenes._Region(0.1).grid  # pylint: disable=protected-access
  separation = _exactly_squared(float(np.sum((grid[0] - grid[1]) ** 2)))
  region = scenes._Region(separation)  # pylint: disable=protected-access
  assert region._far[0, 1] and region.far_from(grid[0])[1]  # pylint: disable=protected-access
  before = scenes._sample_floor_point(_Recorder([0.31, 0.8]))  # pylint: disable=protected-access
  drawn = scenes._sample_floor_point(_Recorder([0.36, 0.5]))  # pylint: disable=protected-access
  apart = math.hypot(drawn[0] - before[0], drawn[1] - before[1])
  region = scenes._Region(apart)  # pylint: disable=protected-access
  point = region.next_point(_Recorder([0.36, 0.5]), [before], region.everywhere(), 0)
  np.testing.assert_array_equal(point, drawn)


def test_with_less_than_an_eighth_free_the_point_comes_from_the_grid_without_draws(region):
  free = np.zeros(len(region.grid), bool)
  count = math.ceil(scenes.MIN_FREE * len(free))
  free[-(count - 1):] = True  # one point short of an eighth
  random = _Recorder()
  point = region.next_point(random, [], free, 0)
  assert random.calls == [('permutation', count - 1)]
  np.testing.assert_array_equal(point, region.grid[len(free) - count + 1])
  free[-count:] = True  # an eighth: drawn
  random = _Recorder([0.33, 0.0])
  region.next_point(random, [], free, 0)
  assert random.calls[0] == (0.31, 0.36)


def test_a_grid_point_is_taken_only_if_it_leaves_room_for_the_rest(region):
  free = np.zeros(len(region.grid), bool)
  free[[0, 1, len(free) - 1]] = True  # the first two a centimetre apart, the last far away
  point = region.next_point(_Recorder(), [], free, 1)
  np.testing.assert_array_equal(point, region.grid[0])
  point = region.next_point(_Recorder(permute=lambda indices: indices[::-1]), [], free, 1)
  np.testing.assert_array_equal(point, region.grid[len(free) - 1])
  assert region.next_point(_Recorder(), [], free, 2) is None  # no three 0.1 m apart


@pytest.mark.parametrize('objects, goals, text', [
    (('a',), ('x',), '1 object and 1 goal'), (('a', 'b'), ('x',), '2 objects and 1 goal'),
    (('a',), ('x', 'y'), '1 object and 2 goals')])
def test_things_that_cannot_be_laid_out_are_refused_by_their_counts(objects, goals, text):
  """No two points of the region lie a metre apart."""
  assert scenes.MAX_RESTARTS == 100
  with pytest.raises(errors.InvalidParameterError) as error:
    scenes.sample_layout(np.random.RandomState(0), objects, goals, 1.0)
  assert str(error.value) == (f'{text} cannot be laid out 1 m apart in the randomised scenes\''
                              f' region ({model.workspace_text()})')


def test_a_layout_gives_each_object_a_point_and_a_yaw_and_each_goal_a_point():
  placed, ends = scenes.sample_layout(np.random.RandomState(3), ('a', 'b'), ('x', 'y', 'z'),
                                      0.08)
  assert list(placed) == ['a', 'b'] and list(ends) == ['x', 'y', 'z']
  points = [xy for xy, _ in placed.values()] + list(ends.values())
  assert all(np.shape(p) == (2,) for p in points)
  assert all(abs(yaw) <= math.pi / 4 for _, yaw in placed.values())
  assert len({yaw for _, yaw in placed.values()}) == 2
  again = scenes.sample_layout(np.random.RandomState(3), ('a', 'b'), ('x', 'y', 'z'), 0.08)
  np.testing.assert_array_equal(again[0]['b'][0], placed['b'][0])
  assert again[0]['b'][1] == placed['b'][1]
  np.testing.assert_array_equal(again[1]['z'], ends['z'])


class _Scene:
  """Answers where the plan's objects and goals are, by name."""

  def object_position(self, name):
    return np.array({'target_object': [0.2, 0.3, 0.0075], 'red': [0.1, 0.2, 0.01],
                     'blue': [0.15, 0.25, 0.02]}[name])

  def object_half_size(self, name):
    return {'target_object': 0.0075, 'red': 0.01, 'blue': 0.02}[name]

  def goal_position(self, name):
    return np.array({'goal_position': [0.2, 0.0, 0.0], 'bin': [0.3, 0.0, 0.04],
                     'tray': [0.3, 0.1, 0.05]}[name])


def test_one_placement_is_checked_through_every_pair_of_corners():
  layouts = scenes.random_layouts(_Scene(), plans.pick_and_place(), 0.15)
  corners = scenes.scene_corners()
  assert len(layouts) == 36
  for index, layout in enumerate(layouts):
    start, end = corners[index // 6], corners[index % 6]
    centre, half = layout.objects['target_object']
    np.testing.assert_array_equal(centre, [*start, 0.0075])
    assert half == 0.0075
    np.testing.assert_array_equal(layout.goals['goal_position'], [*end, 0.0])


def test_one_placement_on_a_raised_goal_keeps_its_height():
  layouts = scenes.random_layouts(_Scene(), plans.pick_and_place('red', 'bin'), 0.15)
  assert len(layouts) == 36
  assert {layout.goals['bin'][2] for layout in layouts} == {0.04}
  assert {layout.objects['red'][0][2] for layout in layouts} == {0.01}


def test_several_placements_are_checked_through_seeded_draws_of_every_object_and_goal():
  plan = (plans.pick('red') + plans.place('red', 'bin') + plans.pick('blue')
          + plans.place('blue', 'tray'))
  assert scenes.LAYOUT_SAMPLES == 64
  layouts = scenes.random_layouts(_Scene(), plan, 0.1)
  again = scenes.random_layouts(_Scene(), plan, 0.1)
  assert len(layouts) == 64
  for layout, same in zip(layouts, again):
    assert sorted(layout.objects) == ['blue', 'red'] and sorted(layout.goals) == ['bin', 'tray']
    for name, half in (('red', 0.01), ('blue', 0.02)):
      np.testing.assert_array_equal(layout.objects[name][0], same.objects[name][0])
      assert layout.objects[name][0][2] == half and layout.objects[name][1] == half
    assert layout.goals['bin'][2] == 0.04 and layout.goals['tray'][2] == 0.05
    points = [np.array(layout.objects[n][0][:2]) for n in ('red', 'blue')] + [
        np.array(layout.goals[n][:2]) for n in ('bin', 'tray')]
    assert all(np.linalg.norm(p - q) >= 0.1 for i, p in enumerate(points) for q in points[:i])
  assert len({tuple(layout.objects['red'][0]) for layout in layouts}) == 64


def test_several_placements_on_one_goal_are_drawn_too():
  plan = (plans.pick('red') + plans.place('red', 'bin') + plans.pick('blue')
          + plans.place('blue', on='red'))
  layouts = scenes.random_layouts(_Scene(), plan, 0.1)
  assert len(layouts) == 64 and sorted(layouts[0].objects) == ['blue', 'red']


def test_a_layout_draws_each_objects_start_then_its_yaw_then_each_goal():
  random = _Recorder([0.33, -0.5, 0.1, 0.33, 0.5])
  placed, ends = scenes.sample_layout(random, ('a',), ('x',), 0.15)
  yaw = (-math.pi / 4, math.pi / 4)
  assert random.calls == [(0.31, 0.36), (-0.8, 0.8), yaw, (0.31, 0.36), (-0.8, 0.8)]
  np.testing.assert_allclose(placed['a'][0], model.workspace_point(0.33, -0.5, 0.0)[:2])
  assert placed['a'][1] == 0.1
  np.testing.assert_allclose(ends['x'], model.workspace_point(0.33, 0.5, 0.0)[:2])
