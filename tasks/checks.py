"""Load-time checks of a pick-and-place plan, reported under the names a user typed.

A plan that cannot succeed is refused when the task is made, not discovered at
the end of an episode: an object the gripper cannot close on, finger tips
below the floor or a palm in the object, a goal in the air, an unreachable
waypoint, a plan longer than the time limit. Each error names the parameter
(`object_half`, `grasp_height`, `goal`, `time_limit`, or the `scene[i]`
composer that set it) and the value or region that would work.
"""

import math
from typing import NamedTuple

import numpy as np

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import feasibility
from cx4_suite import fsm
from cx4_suite import model

SUPPORT_TOLERANCE = 0.001  # m between the goal's height and the top of what it rests on
FLOOR_CLEARANCE = 0.001  # m the finger tips must stay above the floor
PALM_CLEARANCE = 0.001  # m the palm must stay above the object's top
PAD_OVERLAP = 0.002  # m of the object's side a friction grasp's pads must cover


class Origins(NamedTuple):
  """The user-facing name of what set each scene fact: a task parameter or a scene composer."""
  object_xy: str = 'object_xy'
  goal: str = 'goal'
  object_half: str = 'object_half'
  finger_travel: str = 'finger_travel'


_ORIGIN_OF = {composers.PlaceObject: 'object_xy', composers.PlaceGoal: 'goal',
              composers.ResizeObject: 'object_half', composers.ShrinkObject: 'object_half',
              composers.LimitFingerTravel: 'finger_travel'}


def origins(scene, **names):
  """Returns the `Origins` of a task whose user scene is `scene` (resolved composers).

  `names` overrides the default parameter names (a task without `goal` passes
  goal='the goal'); a scene composer that sets a fact takes its place as `scene[i]`.
  """
  fields = Origins(**names)._asdict()
  for index, composer in enumerate(scene):
    field = _ORIGIN_OF.get(type(composer))
    if field is not None:
      fields[field] = f'scene[{index}] ({composer!r})'
  return Origins(**fields)


def check_grasp(physics, grasp, names):
  """Raises `InfeasibleGraspError` unless a grasp of mode `grasp` can close on the object."""
  check = feasibility.check_grasp(physics)
  if check.feasible(grasp):
    return
  half, travel = physics.object_half_size(), float(physics.finger_joint_range[0][1])
  if check.clearance < check.margin:
    needed = travel + (check.margin - check.clearance) / 2
    advice = (f'{names.finger_travel} must be at least {needed:.4f} m (at most'
              f' {model.finger_travel_max():g}), or {names.object_half} at most'
              f' {half - (check.margin - check.clearance) / 2:.4f} m')
  else:
    advice = (f'{names.object_half} must be at least'
              f' {(check.closed_gap + check.margin) / 2:.4f} m for the fingers to squeeze it')
  raise errors.InfeasibleGraspError(
      f'{names.object_half} = {half:g} m with {names.finger_travel} = {travel:g} m: {grasp}'
      f' grasp: {check.verdict(grasp)}; {advice}')


def check_clearances(params, physics, names):
  """Raises `InvalidParameterError` if the grasp puts the finger tips below the floor or
  under the place's support, the palm into the object, or (friction) the pads above it."""
  reach = feasibility.tool_reach(physics)
  half = physics.object_half_size()
  object_z = float(physics.object_position()[2])
  tips = object_z + params.grasp_height - reach.finger_tips
  lowest = FLOOR_CLEARANCE - object_z + reach.finger_tips
  if tips < FLOOR_CLEARANCE:
    raise errors.InvalidParameterError(
        f'grasp_height = {params.grasp_height:g} m puts the finger tips at z = {tips:.4f} m, below'
        f' the floor: grasp_height must be at least {lowest:.4f} m', parameter='grasp_height')
  palm = params.grasp_height + reach.palm - half
  if palm < PALM_CLEARANCE:
    raise errors.InvalidParameterError(
        f'grasp_height = {params.grasp_height:g} m puts the palm {-palm * 1000:.1f} mm into the'
        f' {2 * half * 1000:.0f} mm object: grasp_height must be at least'
        f' {half - reach.palm + PALM_CLEARANCE:.4f} m', parameter='grasp_height')
  if params.grasp == 'friction' and params.grasp_height - reach.finger_tips > half - PAD_OVERLAP:
    raise errors.InvalidParameterError(
        f'grasp_height = {params.grasp_height:g} m leaves the finger pads above the object:'
        f' a friction grasp needs grasp_height at most'
        f' {half - PAD_OVERLAP + reach.finger_tips:.4f} m', parameter='grasp_height')


def check_goal_supported(physics, support_top, names, support='the floor'):
  """Raises `InvalidParameterError` unless the goal lies on its support (height `support_top`, m)."""
  goal = physics.goal_position()
  if abs(goal[2] - support_top) > SUPPORT_TOLERANCE:
    raise errors.InvalidParameterError(
        f'{names.goal} = {np.round(goal, 4).tolist()} m: the goal must lie on {support}'
        f' (z = {support_top:g} m), where the released object can rest; it is'
        f' {goal[2] - support_top:+.4f} m off it', parameter=names.goal)


_HEIGHT_OF = {fsm.APPROACH: 'approach_height', fsm.DESCEND: 'grasp_height',
              fsm.LIFT: 'lift_height', fsm.MOVE: 'carry_height', fsm.PLACE: 'grasp_height'}


def check_reachable(solver, params, physics, names):
  """Raises `UnreachableTargetError` naming the parameter of the first unreachable waypoint.

  A waypoint outside the top-down workspace's ring sector blames the object's
  or the goal's position; one inside it, its height.
  """
  joints = physics.home_arm_pose()
  points = fsm.waypoints(params, physics.object_position(), physics.goal_position(),
                         physics.object_half_size())
  for state, point in points:
    result = solver.solve(joints, point, params.tool_axis)
    if not result.converged:
      raise errors.UnreachableTargetError(_unreachable(state, point, result, names))
    joints = result.joint_positions


def _unreachable(state, point, result, names):
  radius = math.hypot(point[0] - model.BASE_XY[0], point[1] - model.BASE_XY[1])
  angle = math.atan2(point[1] - model.BASE_XY[1], model.BASE_XY[0] - point[0])
  in_sector = (model.WORKSPACE_RADIUS[0] <= radius <= model.WORKSPACE_RADIUS[1]
               and abs(angle) <= model.WORKSPACE_ANGLE)
  if in_sector:
    culprit = _HEIGHT_OF[state]
  else:
    culprit = names.object_xy if state in (fsm.APPROACH, fsm.DESCEND, fsm.LIFT) else names.goal
  return (f'{culprit}: the {state} waypoint {np.round(point, 4).tolist()} m cannot be reached'
          f' with the tool pointing down (it lies {radius:.3f} m from the base axis at'
          f' {angle:+.2f} rad, {point[2]:.3f} m up; remaining IK error'
          f' {result.position_error * 1000:.1f} mm); the arm reaches {model.workspace_text()}')


def check_plan_time(params, physics, scenes, time_limit, settle_time, control_timestep):
  """Raises `InvalidParameterError` if the plan of any of `scenes` outlasts `time_limit` (s).

  Args:
    params: the `fsm.PickPlaceParams`.
    physics: the task's physics at its start pose.
    scenes: (object position, goal position) pairs (m) to plan through: the
      scene itself, or the corners of a randomised scene's region.
    time_limit, settle_time, control_timestep: s.
  """
  start = physics.end_effector_position()
  half = physics.object_half_size()
  longest = 0
  for obj, goal in scenes:
    points = fsm.waypoints(params, obj, goal, half)
    longest = max(longest, fsm.planned_steps(params, start, points, control_timestep,
                                             settle_time))
  needed = longest * control_timestep
  if needed > time_limit + 1e-9:
    raise errors.InvalidParameterError(
        f'time_limit = {time_limit:g} s is shorter than the plan, which needs {needed:.2f} s'
        f' (motions at v_max {params.v_max:g} m/s, six dwells of {params.dwell:g} s, two grips'
        f' of {params.grip_time:g} s, settling {settle_time:g} s): time_limit must be at least'
        f' {math.ceil(needed / control_timestep - 1e-9) * control_timestep:.2f} s',
        parameter='time_limit')
