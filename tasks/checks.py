"""Load-time checks of a pick-and-place plan, reported under the names a user typed.

A plan that cannot succeed is refused when the task is made, not discovered at
the end of an episode: an object the gripper cannot close on, finger tips
below the floor or a palm in the object, a LIFT too short for the tool to rise
(a step profile), a goal in the air, an unreachable waypoint, a plan longer
than the time limit. Each error names the parameter (`object_half`,
`grasp_height`, `profile`, `goal`, `time_limit`, or the `scene[i]` composer
that set it) and the value or region that would work; an advised size or
height is rounded to 0.1 mm on the side that works.
"""

import math
from typing import NamedTuple, Optional

import numpy as np

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import feasibility
from cx4_suite import fsm
from cx4_suite import model
from cx4_suite import plans
from cx4_suite import trajectory
from cx4_suite.plans import geometry
from cx4_suite.plans import timing

SUPPORT_TOLERANCE = 0.001  # m between the goal's height and the top of what it rests on
FLOOR_CLEARANCE = 0.001  # m the finger tips must stay above the floor
PALM_CLEARANCE = 0.001  # m the palm must stay above the object's top
PAD_OVERLAP = 0.002  # m of the object's side a friction grasp's pads must cover
MIN_LIFT_STEPS = 2  # control steps LIFT must last for the tool to rise before its end is judged
ADVICE_STEP = 1e-4  # m: an advised size or height is rounded to this, towards the side that works
_SLACK = 1e-6  # of ADVICE_STEP: a limit within it of a step is taken past that step (float error)


class Origins(NamedTuple):
  """The user-facing name of what set each scene fact: a task parameter or a scene composer.

  `grasp_height` is None for a task that fixes it: advice then names the object's size.
  """
  object_xy: str = 'object_xy'
  goal: str = 'goal'
  object_half: str = 'object_half'
  finger_travel: str = 'finger_travel'
  grasp_height: Optional[str] = 'grasp_height'


def object_origins(name, scene=()):
  """Returns the `Origins` of an object a composer added (`add_object`), as errors name it;
  a composer of the user's `scene` that sets one of its facts later takes its place."""
  fields = Origins(object_xy=f'the start of object {name!r} (add_object xy)',
                   object_half=f'object {name!r} half_size (add_object)')._asdict()
  return Origins(**_named_by(fields, scene, name))


def origins(scene, **names):
  """Returns the `Origins` of a task whose user scene is `scene` (resolved composers).

  `names` overrides the default parameter names (a task without `goal` passes
  goal='the goal'); a scene composer that sets a fact of the scene's own object or goal
  (its `changes`) takes its place as `scene[i]`.
  """
  return Origins(**_named_by(Origins(**names)._asdict(), scene, None))


def _named_by(fields, scene, subject):
  """Returns `fields` with each fact that a composer of `scene` sets for `subject` (None: the
  scene's own object and goal) named by that composer, `scene[i] (its repr)`."""
  own = (None, model.OBJECT_BODY, model.GOAL_SITE)
  for index, composer in enumerate(scene):
    if composer.subject != subject and not (subject is None and composer.subject in own):
      continue
    if isinstance(composer, composers.AddObject):
      continue  # it adds the object its fields name already
    for field in composer.changes:
      if field in fields:
        fields[field] = f'scene[{index}] ({composer!r})'
  return fields


def check_grasp(physics, grasp, names, object_name=None):
  """Raises `InfeasibleGraspError` unless a grasp of mode `grasp` can close on the object
  `object_name` (None: the scene's default).

  The message advises the finger travel or object half-size (or both) that would work.
  """
  check = feasibility.check_grasp(physics, object_name=object_name)
  if check.feasible(grasp):
    return
  half, travel = physics.object_half_size(object_name), float(physics.finger_joint_range[0][1])
  travel_max = model.finger_travel_max()

  def travel_for(object_half):
    """The least travel whose open gap passes around a cube of `object_half` (m)."""
    return _up(travel + (2 * object_half + check.margin - check.open_gap) / 2)

  advice = []
  if check.clearance < check.margin and (grasp == 'weld' or check.squeeze >= check.margin):
    needed = travel_for(half)
    if needed <= travel_max:
      advice.append(f'{names.finger_travel} must be at least {needed:.4f} m (at most'
                    f' {travel_max:g})')
  widest = _down((check.open_gap - check.margin) / 2)  # m, half-size the open fingers pass
  narrowest = _up((check.closed_gap + check.margin) / 2) if grasp == 'friction' else 0.0
  if narrowest <= widest:
    if half > widest:
      advice.append(f'{names.object_half} must be at most {widest:.4f} m')
    elif half < narrowest:
      advice.append(f'{names.object_half} must be at least {narrowest:.4f} m for the fingers'
                    ' to squeeze it')
  if not advice:
    advice.append(f'{names.object_half} must be at least {narrowest:.4f} m for the fingers to'
                  f' squeeze it, with {names.finger_travel} at least'
                  f' {travel_for(narrowest):.4f} m for them to pass around it')
  raise errors.InfeasibleGraspError(
      f'{names.object_half} = {half:g} m with {names.finger_travel} = {travel:g} m: {grasp}'
      f' grasp: {check.verdict(grasp)}; {", or ".join(advice)}')


def check_clearances(params, physics, names, object_name=None):
  """Raises `InvalidParameterError` if the grasp of object `object_name` (None: the default)
  puts the finger tips below the floor or under the place's support, the palm into the
  object, or (friction) the pads above it."""
  reach = feasibility.tool_reach(physics)
  half = physics.object_half_size(object_name)
  height = params.grasp_height
  object_z = float(physics.object_position(object_name)[2])
  tips = object_z + height - reach.finger_tips
  if tips < FLOOR_CLEARANCE:
    # The object rests on the floor: its centre is `half` up, so a larger one lifts the tips.
    _refuse_grasp_height(
        params, names, f'puts the finger tips at z = {tips:.4f} m, less than'
        f' {FLOOR_CLEARANCE * 1000:g} mm above the floor',
        f'at least {_up(FLOOR_CLEARANCE - object_z + reach.finger_tips):.4f}',
        f'at least {_up(FLOOR_CLEARANCE + reach.finger_tips - height):.4f}')
  palm = height + reach.palm - half
  if palm < PALM_CLEARANCE:
    _refuse_grasp_height(
        params, names, f'puts the palm {palm * 1000:+.1f} mm from the top of the'
        f' {2 * half * 1000:.0f} mm object (it must stay {PALM_CLEARANCE * 1000:g} mm above it)',
        f'at least {_up(half - reach.palm + PALM_CLEARANCE):.4f}',
        f'at most {_down(height + reach.palm - PALM_CLEARANCE):.4f}')
  if params.grasp == 'friction' and height - reach.finger_tips > half - PAD_OVERLAP:
    _refuse_grasp_height(
        params, names, f'leaves the finger pads less than {PAD_OVERLAP * 1000:g} mm down the'
        ' object\'s side, too little for a friction grasp to squeeze',
        f'at most {_down(half - PAD_OVERLAP + reach.finger_tips):.4f}',
        f'at least {_up(height - reach.finger_tips + PAD_OVERLAP):.4f}')


def _refuse_grasp_height(params, names, problem, height_bound, half_bound):
  """Raises the error of a grasp height that `problem`s, with the grasp height (or, for a
  task that fixes it, the object half-size) within its bound (m) that would work."""
  if names.grasp_height is None:
    raise errors.InvalidParameterError(
        f'the task\'s grasp height of {params.grasp_height:g} m {problem}:'
        f' {names.object_half} must be {half_bound} m', parameter=names.object_half)
  raise errors.InvalidParameterError(
      f'{names.grasp_height} = {params.grasp_height:g} m {problem}: {names.grasp_height} must be'
      f' {height_bound} m', parameter=names.grasp_height)


def _up(value):
  """Returns `value` (m) rounded up to ADVICE_STEP."""
  return math.ceil(value / ADVICE_STEP + _SLACK) * ADVICE_STEP


def _down(value):
  """Returns `value` (m) rounded down to ADVICE_STEP."""
  return math.floor(value / ADVICE_STEP - _SLACK) * ADVICE_STEP


def check_lift(params, control_timestep):
  """Raises `InvalidParameterError` if LIFT ends before the tool can rise.

  The machine judges at the end of LIFT whether the object rose with the tool:
  a LIFT of one control step ends before the arm has moved, and the judgement
  is then decided by noise.
  """
  def lift_steps(height):
    lift = timing.segment(np.zeros(3), height * geometry.UP, params, control_timestep)
    return 0 if lift.travelled else lift.n_steps

  steps = lift_steps(params.lift_height)
  if steps >= MIN_LIFT_STEPS:
    return
  if lift_steps(fsm.MAX_LIFT_HEIGHT) < MIN_LIFT_STEPS:
    allowed = [name for name in trajectory.PROFILES if name != params.profile]
    raise errors.InvalidParameterError(
        f'profile = {params.profile!r} ends every motion in one control step, before the arm'
        ' has moved, so the end of LIFT cannot see the object rise with the gripper: profile'
        f' must be one of {", ".join(map(repr, allowed))}', parameter='profile')
  low, high = params.lift_height, fsm.MAX_LIFT_HEIGHT
  while high - low > ADVICE_STEP * _SLACK:
    middle = (low + high) / 2
    low, high = (low, middle) if lift_steps(middle) >= MIN_LIFT_STEPS else (middle, high)
  raise errors.InvalidParameterError(
      f'lift_height = {params.lift_height:g} m is lifted in {steps} control step(s) at v_max'
      f' {params.v_max:g} m/s and a_max {params.a_max:g} m/s^2, too few for the tool to rise'
      f' before the end of LIFT judges whether the object rose with it (at least'
      f' {MIN_LIFT_STEPS}): lift_height must be at least {_up(high):.4f} m',
      parameter='lift_height')


def check_goal_supported(physics, support_top, names, support='the floor', goal=None):
  """Raises `InvalidParameterError` unless goal `goal` (None: the default) lies on its support
  (height `support_top`, m)."""
  name = names.goal if goal in (None, model.GOAL_SITE) else f'goal {goal!r} (add_goal xyz)'
  goal = physics.goal_position(goal)
  if abs(goal[2] - support_top) > SUPPORT_TOLERANCE:
    raise errors.InvalidParameterError(
        f'{name} = {np.round(goal, 4).tolist()} m: the goal must lie on {support}'
        f' (z = {support_top:g} m), where the released object can rest; it is'
        f' {goal[2] - support_top:+.4f} m off it', parameter=name)


_HEIGHT_OF = {plans.APPROACH: 'approach_height', plans.DESCEND: 'grasp_height',
              plans.LIFT: 'lift_height', plans.MOVE: 'carry_height', plans.PLACE: 'grasp_height',
              plans.RETREAT: 'the retreat height', plans.MOVE_TO: 'the move_to position'}


def check_plan_reachable(solver, params, physics, names, plan=None):
  """Raises `UnreachableTargetError` naming the parameter of the first unreachable waypoint
  of `plan` (None: the chapter's pick and place) through the scene as `physics` has it.

  A waypoint outside the top-down workspace's ring sector blames the object's
  or the goal's position; one inside it, its height.
  """
  plan = plans.pick_and_place() if plan is None else plan
  joints = physics.home_arm_pose()
  for waypoint in geometry.waypoints(plan, params, geometry.layout(physics, plan)):
    result = solver.solve(joints, waypoint.point, params.tool_axis)
    if not result.converged:
      raise errors.UnreachableTargetError(_unreachable(waypoint, result, names))
    joints = result.joint_positions


def _culprit(waypoint, names):
  """The name of what put an out-of-reach `waypoint` where it is."""
  primitive = waypoint.primitive
  if isinstance(primitive, plans.Pick):
    name = plans.object_name(primitive.object)
    return names.object_xy if name == model.OBJECT_BODY else f'the start of object {name!r}'
  if isinstance(primitive, plans.Place):
    if primitive.on is not None:
      return f'the top of object {primitive.on!r}'
    name = plans.goal_name(primitive.goal)
    return names.goal if name == model.GOAL_SITE else f'goal {name!r}'
  return f'{primitive!r}'


def _unreachable(waypoint, result, names):
  state, point = waypoint.state, waypoint.point
  radius = math.hypot(point[0] - model.BASE_XY[0], point[1] - model.BASE_XY[1])
  angle = math.atan2(point[1] - model.BASE_XY[1], model.BASE_XY[0] - point[0])
  in_sector = (model.WORKSPACE_RADIUS[0] <= radius <= model.WORKSPACE_RADIUS[1]
               and abs(angle) <= model.WORKSPACE_ANGLE)
  culprit = _HEIGHT_OF[state] if in_sector else _culprit(waypoint, names)
  return (f'{culprit}: the {state} waypoint {np.round(point, 4).tolist()} m cannot be reached'
          f' with the tool pointing down (it lies {radius:.3f} m from the base axis at'
          f' {angle:+.2f} rad, {point[2]:.3f} m up; remaining IK error'
          f' {result.position_error * 1000:.1f} mm); the arm reaches {model.workspace_text()}')


def check_plan_time(params, physics, layouts, time_limit, settle_time, control_timestep,
                    plan=None):
  """Raises `InvalidParameterError` if `plan` (None: the chapter's) through any of `layouts`
  outlasts `time_limit` (s).

  Args:
    params: the `fsm.PickPlaceParams`.
    physics: the task's physics at its start pose.
    layouts: the `geometry.Layout`s to plan through: the scene itself, or the
      corners of a randomised scene's region.
    time_limit, settle_time, control_timestep: s.
    plan: the `plans.Plan`.
  """
  plan = plans.pick_and_place() if plan is None else plan
  start = physics.end_effector_position()
  longest = 0
  for where in layouts:
    points = geometry.waypoints(plan, params, where)
    longest = max(longest, timing.planned_steps(plan, params, start, points, control_timestep,
                                               settle_time))
  needed = longest * control_timestep
  if needed > time_limit + 1e-9:
    dwells = sum(state in plans.DWELLS for state in plan.states)
    grips = sum(state in (plans.GRASP, plans.RELEASE) for state in plan.states)
    raise errors.InvalidParameterError(
        f'time_limit = {time_limit:g} s is shorter than the plan, which needs {needed:.2f} s'
        f' (motions at v_max {params.v_max:g} m/s, {_count(dwells)} dwells of'
        f' {params.dwell:g} s, {_count(grips)} grips of {params.grip_time:g} s, settling'
        f' {settle_time:g} s): time_limit must be at least'
        f' {math.ceil(needed / control_timestep - 1e-9) * control_timestep:.2f} s',
        parameter='time_limit')


def _count(number):
  """Returns `number` in words up to twelve (the chapter's "six dwells"), else in digits."""
  words = ('no', 'one', 'two', 'three', 'four', 'five', 'six', 'seven', 'eight', 'nine', 'ten',
           'eleven', 'twelve')
  return words[number] if number < len(words) else str(number)
