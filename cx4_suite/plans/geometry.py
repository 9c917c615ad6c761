"""Where a plan takes the tool: the end of each motion, on the physics or on a layout.

`motion_target` is the one geometry of a plan: the machine (`fsm.Machine`) runs it
on the physics, and `waypoints` runs it on a `Layout` of the scene (where each
object starts and each goal lies), so that the load-time checks judge each leg by
what the machine will do.
"""

from typing import NamedTuple, Optional

import numpy as np

from cx4_suite.plans.primitives import Primitive, goal_name, object_name
from cx4_suite.plans.states import (APPROACH, DESCEND, GRASP, LIFT, MOTIONS, MOVE, MOVE_TO,
                                    PLACE, RELEASE)

UP = np.array([0.0, 0.0, 1.0])


class Layout(NamedTuple):
  """Where a plan's things are before it runs: each object's centre and half-size, each goal.

  It answers the scene questions the plan's geometry asks (`motion_target`) by the
  names the physics answers them, so the load-time checks walk a plan through a
  layout by the same geometry as the machine walks it through the physics.
  """
  objects: dict  # name -> (centre (3,), half-size), m
  goals: dict  # name -> position (3,), m

  def object_position(self, name=None):
    """Returns object `name`'s centre (m; None: the default object)."""
    return np.asarray(self.objects[object_name(name)][0], dtype=float)

  def object_half_size(self, name=None):
    """Returns object `name`'s half-size (m)."""
    return self.objects[object_name(name)][1]

  def goal_position(self, name=None):
    """Returns goal `name`'s position (m; None: the default goal)."""
    return np.asarray(self.goals[goal_name(name)], dtype=float)


def layout(physics, plan):
  """Returns the `Layout` of the objects and goals `plan` uses, read from `physics`."""
  names = set(plan.objects()) | {on for _, _, on in plan.placements if on is not None}
  objects = {name: (physics.object_position(name), physics.object_half_size(name))
             for name in names}
  return Layout(objects, {name: physics.goal_position(name) for name in plan.goals()})


def motion_target(state, primitive, params, scene, tool, grasp_offset):
  """Returns where the tool point should be at the end of motion `state` of `primitive` (m).

  Args:
    state: a name of MOTIONS.
    primitive: the primitive whose state it is.
    params: the `fsm.PickPlaceParams` of the heights.
    scene: where the objects and goals are when the motion starts: the physics (the
      machine's), or a `Layout` (the load-time checks'); both answer `object_position`,
      `object_half_size` and `goal_position` by name.
    tool: the tool point where the motion starts (m).
    grasp_offset: the tool point less the held object's centre (m), for PLACE: the
      machine's is measured when the grasp closes, a plan's is `planned_grasp_offset`.
  """
  if state == APPROACH:
    return scene.object_position(primitive.object) + params.approach_height * UP
  if state == DESCEND:
    return scene.object_position(primitive.object) + params.grasp_height * UP
  if state == LIFT:
    return tool + params.lift_height * UP
  if state == MOVE:
    return place_target(primitive, scene) + params.carry_height * UP
  if state == PLACE:  # lower the object until its bottom face reaches the target's height
    object_half = scene.object_half_size(primitive.object)
    return place_target(primitive, scene) + object_half * UP + grasp_offset
  if state == MOVE_TO:
    return np.array(primitive.position)
  height = params.approach_height if primitive.height is None else primitive.height
  return tool + height * UP  # RETREAT


def place_target(primitive, scene):
  """Returns where `primitive` (a `Place`) sets its object's bottom (m) in `scene` (a physics
  or a `Layout`): its goal, or the top face of the object it goes on."""
  if primitive.on is None:
    return scene.goal_position(primitive.goal)
  return scene.object_position(primitive.on) + scene.object_half_size(primitive.on) * UP


def planned_grasp_offset(params):
  """The grasp offset a plan is walked with: `grasp_height` straight up (m)."""
  return params.grasp_height * UP


class Waypoint(NamedTuple):
  """The end of one motion of a plan."""
  state: str
  point: np.ndarray  # m, the tool point there
  carried: Optional[str]  # the object carried through the motion, or None
  primitive: Primitive


def waypoints(plan, params, where):
  """Returns the `Waypoint`s of `plan` run through `where` (a `Layout`), in order.

  Each motion's end is `motion_target`'s, as the machine computes it, from the end of
  the motion before; the grasp offset is the planned one (`planned_grasp_offset`), and
  a placed object is taken to rest centred on its target from its release on.
  """
  offset = planned_grasp_offset(params)
  tool, held, points = None, None, []
  for primitive in plan:
    for state in primitive.states:
      if state in MOTIONS:
        tool = motion_target(state, primitive, params, where, tool, offset)
        points.append(Waypoint(state, tool, held, primitive))
      elif state == GRASP:
        held = object_name(primitive.object)
      elif state == RELEASE:
        resting = place_target(primitive, where) + where.object_half_size(held) * UP
        where = where._replace(objects={**where.objects,
                                        held: (resting, where.object_half_size(held))})
        held = None
  return points
