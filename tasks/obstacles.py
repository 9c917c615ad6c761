"""Obstacles judged when a task is made: refused where they overlap the arm at its start
pose, the object, the pedestal, where the object must rest, or the planned path.

The obstacles are the geoms `composers.add_obstacle` lists (`physics.obstacle_geom_ids`),
static axis-aligned boxes. At the start pose every robot geom, the object and a
support body are measured against each obstacle by MuJoCo's own geom distance.
Along the plan (`geometry.waypoints`, the straight motions of the scripted machine
and of the expert) the gripper is swept as the upright cylinder about the tool
point that bounds its geoms at the start pose, so any turn of the wrist stays
inside it, and below it, from the grasp on, the carried object's; either
coming nearer an obstacle than CLEARANCE refuses the task, naming the obstacle
and the motion. During an episode the tasks count the steps the robot or the
object touches an obstacle, and success requires none (failure_reason `collision`).
"""

import itertools
import math

import mujoco
import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.plans import geometry

CLEARANCE = 0.005  # m the swept gripper and object must keep from an obstacle
SAMPLE_SPACING = 0.005  # m between the points at which a motion is swept
_MEASURE_RANGE = 1.0  # m: mj_geomDistance's horizon, beyond any overlap


def boxes(physics):
  """Returns (name, centre, half-extents) of each obstacle, in metres."""
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  return [(physics.model.id2name(geom, 'geom'), raw_data.geom_xpos[geom].copy(),
           raw_model.geom_size[geom].copy()) for geom in physics.obstacle_geom_ids]


def check_start(physics, support=None):
  """Refuses an obstacle that overlaps a robot geom, the object or `support`'s geoms in the
  physics' current (start) state."""
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  others = sorted(physics.robot_geom_ids) + sorted(physics.object_geom_ids)
  if support is not None:
    body = physics.model.name2id(support, 'body')
    others += [int(g) for g in np.flatnonzero(raw_model.geom_bodyid == body)]
  fromto = np.zeros(6)
  for obstacle in physics.obstacle_geom_ids:
    for other in others:
      distance = mujoco.mj_geomDistance(raw_model, raw_data, obstacle, other, _MEASURE_RANGE,
                                        fromto)
      if distance < 0.0:
        name = physics.model.id2name(obstacle, 'geom')
        raise errors.InvalidParameterError(
            f'obstacle {name!r} overlaps {physics.model.id2name(other, "geom")} by'
            f' {-distance * 1000:.1f} mm where the task starts: move it clear of the arm,'
            ' the pedestal and the object', parameter='scene', value=name)


def check_plan(physics, params, layouts, plan=None):
  """Refuses an obstacle that `plan` (None: the chapter's) through any of `layouts`
  (`geometry.Layout`) sweeps the gripper or a carried object through, or that covers where
  an object rests once placed."""
  obstacles = boxes(physics)
  if not obstacles:
    return
  plan = plans.pick_and_place() if plan is None else plan
  gripper = gripper_extent(physics)
  start = physics.end_effector_position()
  offset = geometry.planned_grasp_offset(params)  # the held object's centre below the tool
  for where in layouts:
    points = geometry.waypoints(plan, params, where)
    for waypoint in points:
      if waypoint.state != plans.PLACE:
        continue
      half = where.objects[waypoint.carried][1]
      resting = waypoint.point - offset
      for name, centre, extent in obstacles:
        if _near(resting, (half * math.sqrt(2.0), -half, half), centre, extent):
          raise errors.InvalidParameterError(
              f'obstacle {name!r} covers where {waypoint.carried!r} must rest once placed'
              f' at {np.round(resting, 4).tolist()} m: move it or the goal', parameter='scene',
              value=name)
    previous = start
    for waypoint in points:
      carried = None
      if waypoint.carried is not None:
        half = where.objects[waypoint.carried][1]
        carried = (half * math.sqrt(2.0) + CLEARANCE, -half - CLEARANCE, half + CLEARANCE)
      for tool in _samples(previous, waypoint.point):
        for name, centre, extent in obstacles:
          hit = _near(tool, gripper, centre, extent)
          if not hit and carried is not None:
            hit = _near(tool - offset, carried, centre, extent)
          if hit:
            raise errors.InvalidParameterError(
                f'obstacle {name!r} stands in the way of {waypoint.state}'
                f' ({waypoint.primitive!r}): the gripper or the object it carries would pass'
                f' within {CLEARANCE * 1000:g} mm of it near the tool point'
                f' {np.round(tool, 3).tolist()} m; move it off the path',
                parameter='scene', value=name)
      previous = waypoint.point


def check_region(physics, points):
  """Refuses an obstacle over which a randomised scene could put the object or the goal:
  `points` are floor points (x, y, m) of the region the scenes are drawn from."""
  half = physics.object_half_size() * math.sqrt(2.0)
  for name, centre, extent in boxes(physics):
    for x, y in points:
      if (abs(x - centre[0]) <= extent[0] + half + CLEARANCE
          and abs(y - centre[1]) <= extent[1] + half + CLEARANCE):
        raise errors.InvalidParameterError(
            f'obstacle {name!r} stands in the region randomised scenes draw the object and'
            f' the goal from ({model.workspace_text()}, near ({x:.3f}, {y:.3f}) m): move it'
            ' out of it, or give the scene fixed places (randomize=False)',
            parameter='scene', value=name)


def gripper_extent(physics):
  """Returns (radius, low, high), m: the upright cylinder about the tool point that bounds
  the gripper's geoms now, whatever the wrist's turn, widened by CLEARANCE; low and high
  are its bottom and top relative to the tool point."""
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  gripper = physics.gripper_body_id
  bodies = [body for body in range(raw_model.nbody) if _descends(raw_model, body, gripper)]
  tool = physics.end_effector_position()
  radius, low, high = 0.0, np.inf, -np.inf
  for geom in np.flatnonzero(np.isin(raw_model.geom_bodyid, bodies)):
    centre_local, half_local = raw_model.geom_aabb[geom][:3], raw_model.geom_aabb[geom][3:]
    rotation = raw_data.geom_xmat[geom].reshape(3, 3)
    for corner in itertools.product(*[(-1.0, 1.0)] * 3):
      point = raw_data.geom_xpos[geom] + rotation @ (centre_local + half_local * corner) - tool
      radius = max(radius, math.hypot(point[0], point[1]))
      low, high = min(low, point[2]), max(high, point[2])
  return radius + CLEARANCE, low - CLEARANCE, high + CLEARANCE


def _descends(raw_model, body, ancestor):
  while body > 0:
    if body == ancestor:
      return True
    body = raw_model.body_parentid[body]
  return False


def _samples(start, end):
  """Yields points SAMPLE_SPACING apart from `start` to `end`, both included."""
  start, end = np.asarray(start, float), np.asarray(end, float)
  count = max(1, math.ceil(np.linalg.norm(end - start) / SAMPLE_SPACING))
  for fraction in np.linspace(0.0, 1.0, count + 1):
    yield start + fraction * (end - start)


def _near(point, cylinder, centre, extent):
  """Whether the upright cylinder (radius, bottom, top relative to `point`) about `point`
  reaches into the box of `centre` and half-`extent`."""
  radius, low, high = cylinder
  if point[2] + high < centre[2] - extent[2] or point[2] + low > centre[2] + extent[2]:
    return False
  dx = max(abs(point[0] - centre[0]) - extent[0], 0.0)
  dy = max(abs(point[1] - centre[1]) - extent[1], 0.0)
  return dx * dx + dy * dy <= radius * radius
