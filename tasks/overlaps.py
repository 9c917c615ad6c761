"""The whole scene checked when a task is made: where things start, and where they go.

Refused, naming both parts: an object that overlaps another object or a robot geom
(the pedestal, the arm at its start pose), by MuJoCo's own geom distance; a goal
where an object placed on it would overlap an object that starts there; a goal or a `move_to` position inside the robot's base (the pedestal and the
turret on it, which the arm's geoms pass through: they do not collide). Obstacles
against the start and the plan are `tasks.obstacles`'.
"""

import itertools
import math

import mujoco
import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.tasks import obstacles

OVERLAP_TOLERANCE = 5e-4  # m two things may sink into each other (resting cubes touch)
BASE_BODIES = (model.ROBOT_ROOT_BODY, 'link1')  # the pedestal and the turret on it
_MEASURE_RANGE = 1.0  # m: mj_geomDistance's horizon, beyond any overlap


def check_starts(physics, origins):
  """Refuses objects that overlap each other or a robot geom where the task starts (the
  physics at its start pose).

  Args:
    physics: the task's physics at its start pose.
    origins: `origins(name)` -> the `checks.Origins` naming what set object `name`.
  """
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  names = physics.object_names()
  geoms = {name: physics.object_ids(name).geom for name in names}
  fromto = np.zeros(6)
  for first, second in itertools.combinations(names, 2):
    depth = -mujoco.mj_geomDistance(raw_model, raw_data, geoms[first], geoms[second],
                                    _MEASURE_RANGE, fromto)
    if depth > OVERLAP_TOLERANCE:
      raise errors.InvalidParameterError(
          f'{_object(first, origins)} and {_object(second, origins)} overlap by'
          f' {depth * 1000:.1f} mm where the task starts: move one of them',
          parameter=origins(second).object_xy, value=second)
  for name in names:
    for geom in sorted(physics.robot_geom_ids):
      depth = -mujoco.mj_geomDistance(raw_model, raw_data, geoms[name], geom, _MEASURE_RANGE,
                                      fromto)
      if depth > OVERLAP_TOLERANCE:
        raise errors.InvalidParameterError(
            f'{_object(name, origins)} overlaps the robot\'s {physics.model.id2name(geom, "geom")}'
            f' by {depth * 1000:.1f} mm at the start pose: move it clear of the pedestal and'
            ' the arm', parameter=origins(name).object_xy, value=name)


def check_goals(physics, plan, origins, randomize):
  """Refuses a goal of `plan` inside the robot's base, or (for a fixed scene) where the object
  placed on it would overlap an object that starts there."""
  base = base_extent(physics)
  for obj, goal, on in plan.placements:
    if on is not None:
      continue
    half = physics.object_half_size(obj)
    resting = physics.goal_position(goal) + [0.0, 0.0, half]
    where = origins(model.OBJECT_BODY).goal if goal == model.GOAL_SITE else f'goal {goal!r}'
    if _in_base(resting, (half * math.sqrt(2.0), -half, half), base):
      raise errors.InvalidParameterError(
          f'{where} {np.round(resting - [0, 0, half], 4).tolist()} m lies inside the robot\'s'
          f' base (the pedestal and the turret, {base[0]:.3f} m about the base axis at'
          f' {model.BASE_XY}): {obj!r} could not rest there; move the goal out',
          parameter=where, value=goal)
    if randomize:
      continue
    for other in physics.object_names():
      if other != obj and _boxes_overlap(resting, half, physics.object_start(other),
                                         physics.object_half_size(other)):
        raise errors.InvalidParameterError(
            f'{where} is where {obj!r} will rest, and {_object(other, origins)} starts there:'
            f' the placement would land on it; move one of them', parameter=where, value=goal)


def check_positions(physics, plan):
  """Refuses a `move_to` of `plan` whose position puts the gripper inside the robot's base."""
  base = base_extent(physics)
  gripper = obstacles.gripper_extent(physics)
  for index, primitive in enumerate(plan):
    if isinstance(primitive, plans.MoveTo) and _in_base(np.array(primitive.position), gripper,
                                                        base):
      raise errors.InvalidParameterError(
          f'plan step {index} ({primitive!r}) puts the gripper inside the robot\'s base (the'
          f' pedestal and the turret, {base[0]:.3f} m about the base axis at {model.BASE_XY},'
          f' up to {base[1]:.3f} m), which the arm would pass through: route it outside',
          parameter='plan', value=primitive)


def base_extent(physics):
  """Returns (radius, top), m: the upright cylinder about the base axis that bounds the geoms
  of BASE_BODIES where the task starts."""
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  bodies = [physics.model.name2id(name, 'body') for name in BASE_BODIES]
  radius, top = 0.0, 0.0
  for geom in np.flatnonzero(np.isin(raw_model.geom_bodyid, bodies)):
    centre_local, half_local = raw_model.geom_aabb[geom][:3], raw_model.geom_aabb[geom][3:]
    rotation = raw_data.geom_xmat[geom].reshape(3, 3)
    for corner in itertools.product(*[(-1.0, 1.0)] * 3):
      point = raw_data.geom_xpos[geom] + rotation @ (centre_local + half_local * corner)
      radius = max(radius, math.hypot(point[0] - model.BASE_XY[0], point[1] - model.BASE_XY[1]))
      top = max(top, point[2])
  return radius, top


def _in_base(point, cylinder, base):
  """Whether the upright cylinder (radius, bottom, top relative to `point`) about `point`
  reaches into the base's cylinder (radius, top)."""
  radius, low, _ = cylinder
  base_radius, base_top = base
  if point[2] + low >= base_top:
    return False
  return math.hypot(point[0] - model.BASE_XY[0], point[1] - model.BASE_XY[1]) < (
      radius + base_radius)


def _boxes_overlap(centre, half, other_centre, other_half):
  """Whether two upright cubes (centres and half-sizes, m) sink into each other by more than
  OVERLAP_TOLERANCE."""
  reach = half + other_half - OVERLAP_TOLERANCE
  return all(abs(a - b) < reach for a, b in zip(centre, other_centre))


def _object(name, origins):
  """How a message names object `name`: with what set its start."""
  return f'object {name!r} ({origins(name).object_xy})'
