"""Where randomised scenes put things: a ring sector of the floor in front of the arm.

Objects and goals are drawn anywhere in the sector SCENE_RADIUS x SCENE_ANGLE
around the base axis (inside the documented top-down workspace, `model.WORKSPACE_*`,
with room for the approach and carry heights), at least a separation apart,
each object's yaw uniform within SCENE_YAW; `reach` draws its targets over the
same sector. A randomised task's plan is checked at load through the layouts
of `random_layouts`.
"""

import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans

SCENE_RADIUS = (0.31, 0.36)  # m from the base axis
SCENE_ANGLE = 0.8  # rad either side of -X
SCENE_YAW = np.pi / 4  # rad either side of 0
MIN_SEPARATION = 0.15  # m between the object's start and the goal
LAYOUT_SAMPLES = 64  # randomised layouts of several objects a task's plan is checked through
_LAYOUT_SEED = 0


def sample_polar(random):
  """Returns (radius (m), angle (rad)) drawn with `random` from the ring sector, in that
  order."""
  radius = random.uniform(*SCENE_RADIUS)
  return radius, random.uniform(-SCENE_ANGLE, SCENE_ANGLE)


def _sample_floor_point(random):
  return model.workspace_point(*sample_polar(random), 0.0)[:2]


def sample_scene(random):
  """Returns (object xy, object yaw, goal xy) drawn with `random` from the scene region."""
  object_xy = _sample_floor_point(random)
  yaw = random.uniform(-SCENE_YAW, SCENE_YAW)
  goal_xy = _sample_floor_point(random)
  while np.linalg.norm(goal_xy - object_xy) < MIN_SEPARATION:
    goal_xy = _sample_floor_point(random)
  return object_xy, yaw, goal_xy


def sample_layout(random, objects, goals, separation):
  """Returns ({object: (xy, yaw)}, {goal: xy}) drawn with `random` from the scene region, every
  two points at least `separation` (m) apart.

  Raises:
    InvalidParameterError: if 1000 tries find no such layout (too many things, too far apart).
  """
  count = len(objects) + len(goals)
  for _ in range(1000):
    points = []
    for _ in range(20 * count):
      point = _sample_floor_point(random)
      if all(np.linalg.norm(point - other) >= separation for other in points):
        points.append(point)
        if len(points) == count:
          break
    if len(points) == count:
      placed = {name: (points[i], random.uniform(-SCENE_YAW, SCENE_YAW))
                for i, name in enumerate(objects)}
      return placed, {name: points[len(objects) + i] for i, name in enumerate(goals)}
  raise errors.InvalidParameterError(
      f'{_things(len(objects), "object")} and {_things(len(goals), "goal")} cannot be laid out'
      f' {separation:g} m apart in the randomised scenes\' region ({model.workspace_text()})')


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
  """Returns the `plans.Layout`s a randomised task's plan is checked through: for one object,
  every pairing of the region's corners; for more, LAYOUT_SAMPLES layouts drawn with a fixed
  seed (corners as well)."""
  where = plans.layout(physics, plan)
  goal_z = {name: position[2] for name, position in where.goals.items()}
  halves = {name: half for name, (_, half) in where.objects.items()}
  objects, goals = plan.objects(), plan.goals()
  if len(objects) == 1 and len(goals) == 1:
    (obj,), (goal,) = objects, goals
    half = halves[obj]
    return [plans.Layout({**where.objects, obj: ([*start, half], half)},
                         {goal: [*end, goal_z[goal]]})
            for start in scene_corners() for end in scene_corners()]
  random = np.random.RandomState(_LAYOUT_SEED)
  layouts = []
  for _ in range(LAYOUT_SAMPLES):
    starts, ends = sample_layout(random, objects, goals, separation)
    layouts.append(plans.Layout(
        {**where.objects, **{name: ([*xy, halves[name]], halves[name])
                             for name, (xy, _) in starts.items()}},
        {name: [*xy, goal_z[name]] for name, xy in ends.items()}))
  return layouts


def _things(count, noun):
  """Returns '1 object', '2 objects'."""
  return f'{count} {noun}{"" if count == 1 else "s"}'
