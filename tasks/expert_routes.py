"""The routes the agents' packaged expert follows through a plan's `move_to` positions.

A plan with `move_to` positions between two of the expert's own phases is followed through
them: a carry first rises as the plan's LIFT does, an approach as its RETREAT does, and
then passes each position in turn. Which points the tool has passed follows from where it
is (`route_target`), so a route whose next point lies behind the last is refused when the
task is made (`check_routes`), as a plan the expert cannot follow at all is
(`check_followable`).
"""

import math
from typing import NamedTuple

from cx4_suite import errors
from cx4_suite import plans
from cx4_suite.plans import geometry

CARRY_SLACK = 0.01  # m below the carry height at which the carry climbs again
ROUTE_REACHED = 0.01  # m short of a move_to position's plane at which the tool has passed it


def check_followable(plan):
  """Refuses a plan the packaged expert cannot follow, naming the primitive: a `wait` (the
  expert has no clock) and a `move_to` after the last `place` (the expert's episode ends
  with its last placement).

  Raises:
    InvalidParameterError: naming the plan step.
  """
  last_place = max(index for index, primitive in enumerate(plan)
                   if isinstance(primitive, plans.Place))
  for index, primitive in enumerate(plan):
    if isinstance(primitive, plans.Wait) or (isinstance(primitive, plans.MoveTo)
                                             and index > last_place):
      raise errors.InvalidParameterError(
          f"plan step {index} ({primitive!r}) cannot be followed by the agents' expert, which"
          ' decides from the observation without a clock and ends with the last placement:'
          " leave it out of a plan with controller='agent'", parameter='plan', value=primitive)


class Route(NamedTuple):
  """The plan's points between two of the expert's own phases, where they include a move_to:
  each (state, point), the tool's, m, and the point the tool leaves for the first."""
  points: tuple
  before: tuple


def routes(plan, params, layout, start):
  """Returns ([carry route of each placement], [approach route of each]) of `plan` through
  `layout` (`geometry.waypoints`) from the tool point `start` (m): a carry's LIFT and move_to
  positions before its MOVE, an approach's RETREAT and move_to positions before its
  APPROACH; None for one without a move_to (the expert's own phases then take it)."""
  carries, approaches = [], []
  points, before, previous = [], None, tuple(start)
  for waypoint in geometry.waypoints(plan, params, layout):
    state, point = waypoint.state, tuple(waypoint.point.tolist())
    if state in (plans.MOVE, plans.APPROACH):
      followed = any(kind == plans.MOVE_TO for kind, _ in points)
      (carries if state == plans.MOVE else approaches).append(
          Route(tuple(points), before) if followed else None)
      points = []
    elif state in (plans.LIFT, plans.RETREAT, plans.MOVE_TO):
      if not points:
        before = previous
      points.append((state, point))
    previous = point
  return carries, approaches


def check_routes(plan, params, layouts, start):
  """Refuses a plan with a route point the expert would not stay past in one of `layouts`
  (the load-time checks', `geometry.Layout`s) from the tool point `start` (m).

  Which route points the tool has passed follows from where it is (`route_target`), so the
  leg after a point must keep the tool past it: beyond a move_to position's plane (within
  ROUTE_REACHED), as high as a LIFT or RETREAT point (within CARRY_SLACK). A next point
  behind that plane or below that height would turn the expert back before it got there.

  Raises:
    InvalidParameterError: naming the route point and the next one.
  """
  for layout in layouts:
    ends = {plans.MOVE: [], plans.APPROACH: []}
    for waypoint in geometry.waypoints(plan, params, layout):
      if waypoint.state in ends:
        ends[waypoint.state].append(tuple(waypoint.point.tolist()))
    carries, approaches = routes(plan, params, layout, start)
    for found, end in zip(carries + approaches, ends[plans.MOVE] + ends[plans.APPROACH]):
      if found is not None:
        _check_legs(found, end)


def _check_legs(route, end):
  """Refuses a `route` (ending at `end`, m) with a leg that leaves the tool short of the
  point it starts from, as `route_target` judges it."""
  targets = [point for _, point in route.points[1:]] + [end]
  for (state, point), source, target in zip(route.points, _sources(route), targets):
    if state == plans.MOVE_TO:
      along, length = _along(point, source, target)
      behind = -along / length if length else 0.0
      short, allowed = behind, ROUTE_REACHED
      what = f'lies {behind:.3f} m behind its plane'
    else:
      short, allowed = point[2] - target[2], CARRY_SLACK
      what = f'lies {short:.3f} m below it'
    if short > allowed:
      shown = tuple(round(v, 4) for v in target)
      raise errors.InvalidParameterError(
          f"the agents' expert cannot follow the plan's {state} point"
          f' {tuple(round(v, 4) for v in point)}: the next point, {shown}, {what} (at most'
          f' {allowed:g} m), and the expert, which judges from where the tool is which points'
          " it has passed, would turn back to it: move the move_to positions, or leave them"
          " out of a plan with controller='agent'", parameter='plan')


def route_target(route, tool):
  """Returns (state, tool target) of the point of `route` after the last the tool has passed,
  or None once it has passed them all: a LIFT or RETREAT point once the tool is as high
  (within CARRY_SLACK), a move_to position once the tool is beyond, or within ROUTE_REACHED
  of, the plane through it across the way it is reached."""
  if route is None:
    return None
  passed = -1
  for index, ((state, point), source) in enumerate(zip(route.points, _sources(route))):
    if state == plans.MOVE_TO:
      along, length = _along(point, source, tool)
      if along > -ROUTE_REACHED * length:
        passed = index
    elif tool[2] >= point[2] - CARRY_SLACK:
      passed = index
  if passed + 1 == len(route.points):
    return None
  state, point = route.points[passed + 1]
  if state == plans.MOVE_TO:
    return state, list(point)
  return state, [tool[0], tool[1], point[2]]  # straight up, as the plan's LIFT or RETREAT


def _sources(route):
  """Returns the point each of `route`'s points is reached from, in order (m)."""
  return [route.before] + [point for _, point in route.points[:-1]]


def _along(point, source, where):
  """Returns (how far `where` lies past `point` along the way from `source` to it, times the
  way's length, m^2; that length, m): `where` is beyond the plane through `point` across the
  way where the first is positive."""
  way = [p - s for p, s in zip(point, source)]
  return (sum((w - p) * d for w, p, d in zip(where, point, way)),
          math.sqrt(sum(d * d for d in way)))
