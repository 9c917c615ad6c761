"""Where randomised scenes put things: a ring sector of the floor in front of the arm.

Objects and goals are drawn anywhere in the sector SCENE_RADIUS x SCENE_ANGLE
around the base axis (inside the documented top-down workspace, `model.WORKSPACE_*`,
with room for the approach and carry heights), at least a separation apart,
each object's yaw uniform within SCENE_YAW; `reach` draws its targets over the
same sector. A randomised task's plan is checked at load through the layouts
of `random_layouts`.
"""

import functools
import math

import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite.plans import geometry

SCENE_RADIUS = (0.31, 0.36)  # m from the base axis
SCENE_ANGLE = 0.8  # rad either side of -X
SCENE_YAW = np.pi / 4  # rad either side of 0
MIN_SEPARATION = 0.15  # m between the object's start and the goal, the tasks' default
LAYOUT_SAMPLES = 64  # randomised layouts of several objects a task's plan is checked through
DRAWS_PER_POINT = 32  # draws of a point from the region before it is drawn from the grid
GRID_SPACING = 0.01  # m between the region's grid points
MIN_FREE = 0.125  # of the grid's points free, below which a point is drawn among them
GRID_TRIES = 32  # grid points tried for a point before its layout starts over
MAX_RESTARTS = 100  # layouts started over before the things are refused as too many
_LAYOUT_SEED = 0


def sample_polar(random):
  """Returns (radius (m), angle (rad)) drawn with `random` from the ring sector, in that
  order."""
  radius = random.uniform(*SCENE_RADIUS)
  return radius, random.uniform(-SCENE_ANGLE, SCENE_ANGLE)


def _sample_floor_point(random):
  """Returns (x, y), m: a point drawn with `random` from the region (`model.workspace_point`'s
  arithmetic, without its array)."""
  radius, angle = sample_polar(random)
  return model.BASE_XY[0] - radius * math.cos(angle), model.BASE_XY[1] + radius * math.sin(angle)


def sample_layout(random, objects, goals, separation):
  """Returns ({object: (xy, yaw)}, {goal: xy}) drawn with `random` from the scene region, every
  two points at least `separation` (m) apart.

  The points are drawn one at a time, in order: each object's start and then its yaw, then
  each goal. A point is drawn from the region again while it lies nearer than `separation`
  to one drawn before, or leaves no room for the points still to come (`_Region.room`);
  after DRAWS_PER_POINT draws it is drawn among the points of the region's grid that do
  neither, and if none does, the layout starts over.

  Raises:
    InvalidParameterError: if MAX_RESTARTS layouts end with no room (too many things, too far
      apart).
  """
  count = len(objects) + len(goals)
  region = _region(separation)
  for _ in range(MAX_RESTARTS):
    free = region.everywhere()
    points, yaws = [], []
    for index in range(count):
      point = region.next_point(random, points, free, count - index - 1)
      if point is None:
        break
      points.append(point)
      free &= region.far_from(point)
      if index < len(objects):
        yaws.append(random.uniform(-SCENE_YAW, SCENE_YAW))
    else:
      placed = {name: (points[i], yaws[i]) for i, name in enumerate(objects)}
      return placed, {name: points[len(objects) + i] for i, name in enumerate(goals)}
  raise errors.InvalidParameterError(
      f'{_things(len(objects), "object")} and {_things(len(goals), "goal")} cannot be laid out'
      f' {separation:g} m apart in the randomised scenes\' region ({model.workspace_text()})')


class _Region:
  """The scene region's floor points GRID_SPACING apart, in the order of their angle, and
  which of them lie nearer than `separation` (m) to each other."""

  def __init__(self, separation):
    self.separation = separation
    radii = np.arange(SCENE_RADIUS[0], SCENE_RADIUS[1] + 1e-9, GRID_SPACING)
    polar = sorted(((radius, angle) for radius in radii
                    for angle in np.linspace(-SCENE_ANGLE, SCENE_ANGLE,
                                             int(2 * SCENE_ANGLE * radius / GRID_SPACING) + 1)),
                   key=lambda entry: (entry[1], entry[0]))
    self.grid = np.array([model.workspace_point(radius, angle, 0.0)[:2]
                          for radius, angle in polar])
    offsets = self.grid[:, None, :] - self.grid[None, :, :]
    self._far = np.sum(offsets ** 2, axis=2) >= separation * separation

  def everywhere(self):
    """Returns a mask of every grid point."""
    return np.ones(len(self.grid), bool)

  def far_from(self, point):
    """Returns the mask of the grid points at least the separation from `point`."""
    return np.sum((self.grid - point) ** 2, axis=1) >= self.separation * self.separation

  def room(self, free, count):
    """Whether the grid points of mask `free` hold `count` points the separation apart,
    taken greedily in the order of their angle."""
    free = free.copy()
    for _ in range(count):
      first = np.argmax(free)
      if not free[first]:
        return False
      free &= self._far[first]
    return True

  def next_point(self, random, points, free, remaining):
    """Returns a point the separation from every one of `points` that leaves room for
    `remaining` more among the grid points `free`, or None if the grid has none."""
    draws = DRAWS_PER_POINT if np.count_nonzero(free) >= MIN_FREE * len(free) else 0
    for _ in range(draws):
      x, y = _sample_floor_point(random)
      if all(math.hypot(x - px, y - py) >= self.separation for px, py in points):
        point = np.array([x, y])
        if not remaining or self.room(free & self.far_from(point), remaining):
          return point
    for index in random.permutation(np.flatnonzero(free))[:GRID_TRIES]:
      if self.room(free & self._far[index], remaining):
        return self.grid[index].copy()
    return None


@functools.lru_cache(maxsize=8)
def _region(separation):
  return _Region(separation)


def scene_points(radii=8, angles=17):
  """Returns floor points (x, y) spread over the randomised scenes' region, its corners
  among them."""
  return [model.workspace_point(radius, angle, 0.0)[:2]
          for radius in np.linspace(*SCENE_RADIUS, radii)
          for angle in np.linspace(-SCENE_ANGLE, SCENE_ANGLE, angles)]


def scene_corners():
  """Returns floor points (x, y) at the corners of the randomised scenes' region."""
  return [model.workspace_point(radius, angle, 0.0)[:2]
          for radius in SCENE_RADIUS for angle in (-SCENE_ANGLE, 0.0, SCENE_ANGLE)]


def random_layouts(physics, plan, separation):
  """Returns the `geometry.Layout`s a randomised task's plan is checked through: for one object,
  every pairing of the region's corners; for more, LAYOUT_SAMPLES layouts drawn with a fixed
  seed (corners as well)."""
  where = geometry.layout(physics, plan)
  goal_z = {name: position[2] for name, position in where.goals.items()}
  halves = {name: half for name, (_, half) in where.objects.items()}
  objects, goals = plan.objects(), plan.goals()
  if len(objects) == 1 and len(goals) == 1:
    (obj,), (goal,) = objects, goals
    half = halves[obj]
    return [geometry.Layout({**where.objects, obj: ([*start, half], half)},
                         {goal: [*end, goal_z[goal]]})
            for start in scene_corners() for end in scene_corners()]
  random = np.random.RandomState(_LAYOUT_SEED)
  layouts = []
  for _ in range(LAYOUT_SAMPLES):
    starts, ends = sample_layout(random, objects, goals, separation)
    layouts.append(geometry.Layout(
        {**where.objects, **{name: ([*xy, halves[name]], halves[name])
                             for name, (xy, _) in starts.items()}},
        {name: [*xy, goal_z[name]] for name, xy in ends.items()}))
  return layouts


def _things(count, noun):
  """Returns '1 object', '2 objects'."""
  return f'{count} {noun}{"" if count == 1 else "s"}'
