"""The pick-and-place environment: its plan checked at load, its task scripted or an agent's.

`build` is what `pick_place`, `plan_task` and `stack` end in: it checks the
parameters, every object the plan picks and every goal it places on (grasp,
clearances, reach, obstacles, time: `tasks.checks`, `tasks.obstacles`), then
makes the `control.Environment` of a `scripted_place.ScriptedPickPlace` or of
an `agent_place.AgentPickPlace` (which observes the scene's own object and goal:
`AgentPlaceSequence`, which observes the object whose turn it is, for any other
plan).
"""

import contextlib
import copy

import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans
from cx4_suite import validation
from cx4_suite.plans import geometry
from cx4_suite.plans import scene_checks
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import agent_place
from cx4_suite.tasks import checks
from cx4_suite.tasks import common
from cx4_suite.tasks import expert_routes
from cx4_suite.tasks import obstacles
from cx4_suite.tasks import overlaps
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes
from cx4_suite.tasks import scripted_place


def _check_agent_only(**values):
  """Refuses an agent's parameter set away from its default on a scripted task."""
  for name, (value, default) in values.items():
    if value != default:
      raise errors.InvalidParameterError(
          f'{name}={value!r} applies to an agent only, and the state machine drives this'
          f" task (controller='scripted'): pass controller='agent' with it, or leave"
          f' {name} at its default {default!r}', parameter=name, value=value)


def _check_goals_apart(physics, tolerance, placements):
  """Refuses a fixed goal within the success tolerance of its object's start: such an
  episode would succeed before anything moved."""
  for obj, goal, on in placements:
    if on is not None:
      continue
    start, end = physics.object_position(obj), physics.goal_position(goal)
    apart = float(np.hypot(*(end - start)[:2]))
    if apart <= tolerance.xy:
      parameter = 'goal' if goal == model.GOAL_SITE else f'goal {goal!r}'
      whose = "the object's" if obj == model.OBJECT_BODY else f'object {obj!r}\'s'
      raise errors.InvalidParameterError(
          f'the {parameter} {np.round(end, 4).tolist()} m lies {apart:.4f} m from {whose} start'
          f' {np.round(start, 4).tolist()} m, within the success'
          f' tolerance {tolerance.xy:g} m: the episode would succeed before anything moved;'
          f' place the goal at least {scenes.MIN_SEPARATION:g} m away (as randomised scenes do)',
          parameter='goal', value=end)


def build(physics, params, tolerance, names, controller, action, reward, terminate_on_success,
          randomize, settle_time, time_limit, random, environment_kwargs, support=None,
          plan=None, separation=scenes.MIN_SEPARATION, scene=()):
  """Checks the plan on `physics` and returns the pick-and-place environment.

  A scene that varies per episode is checked at every combination of the extremes of
  the starts, sizes and goals it varies (`variation.Variation.corners`), an error then
  naming the values at which it fails.

  Args:
    physics: the task's composed physics.
    params: the `fsm.PickPlaceParams`.
    tolerance: the `rewards.Tolerance` of success.
    names: the `checks.Origins` the errors name.
    controller: 'scripted' or 'agent'.
    action, reward, terminate_on_success: an agent's action mode, reward, and
      whether its episodes end on success.
    randomize: whether every episode draws its scene.
    settle_time, time_limit: s, whole numbers of control steps.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: for `control.Environment`.
    support: None when the goal lies on the floor, else the free body it lies on.
    plan: the `plans.Plan` (None: the chapter's pick and place of the scene's object).
    separation: m between every two objects and goals of a randomised scene.
    scene: the user's composers, which the errors about added objects name.

  Raises:
    InfeasibleGraspError, InvalidParameterError, UnknownNameError, UnreachableTargetError:
      for a plan that cannot succeed (see `tasks.checks`, `tasks.overlaps`,
      `tasks.obstacles`, `scene_checks.check_in_scene`).
  """
  plan = plans.pick_and_place() if plan is None else plan
  terminate_on_success, randomize = _check_arguments(
      physics, params, plan, controller, action, reward, terminate_on_success, randomize,
      environment_kwargs)
  kinds = dict(randomize=randomize, support=support, random=random, plan=plan,
               separation=separation)
  if controller == 'scripted':
    task = scripted_place.ScriptedPickPlace(params, tolerance, settle_time=settle_time, **kinds)
  else:
    task = _agent_task(params, tolerance, action, reward, terminate_on_success, kinds)
  env = common.environment(physics, task, time_limit, environment_kwargs)

  def origins(name):
    return names if name == model.OBJECT_BODY else checks.object_origins(name, scene)

  for corner, values in physics.variation.corners() or [(None, {})]:
    with _at_corner(physics, task, corner, values):
      layouts = _layouts(physics, plan, randomize, separation)
      _check_scene(physics, params, tolerance, names, origins, plan, task, randomize, support,
                   layouts)
      if controller == 'scripted':
        checks.check_plan_time(params, physics, layouts, time_limit, settle_time,
                               common.CONTROL_TIMESTEP, plan)
  return env


def _check_arguments(physics, params, plan, controller, action, reward, terminate_on_success,
                     randomize, environment_kwargs):
  """Checks `build`'s arguments and the plan against the scene's names and the lift's
  timing, before any task is made; returns (terminate_on_success, randomize) as bools."""
  validation.choice('action', action, actions_lib.MODES)
  validation.choice('reward', reward, rewards.REWARDS)
  terminate_on_success = validation.boolean('terminate_on_success', terminate_on_success)
  if controller == 'scripted':
    _check_agent_only(action=(action, 'joint'), reward=(reward, 'dense'),
                      terminate_on_success=(terminate_on_success, True))
  randomize = validation.boolean('randomize', randomize)
  common.check_environment_kwargs(environment_kwargs)
  scene_checks.check_in_scene(plan, physics.object_names(), physics.goal_names(),
                       physics.object_starts(), common.CONTROL_TIMESTEP)
  if controller == 'agent':
    expert_routes.check_followable(plan)
  checks.check_lift(params, common.CONTROL_TIMESTEP)
  _check_variation(physics.variation, randomize)
  return terminate_on_success, randomize


def _agent_task(params, tolerance, action, reward, terminate_on_success, kinds):
  """The agents' task of the plan in `kinds`: `AgentPickPlace` for the chapter's placement,
  whose observations are the scene's own object's, else `AgentPlaceSequence`."""
  if kinds['plan'].placements == agent_place.CHAPTER_PLACEMENT:
    return agent_place.AgentPickPlace(params, tolerance, action, reward, terminate_on_success,
                                      **kinds)
  return agent_place.AgentPlaceSequence(params, tolerance, action, reward, terminate_on_success,
                                        **kinds)


def _check_scene(physics, params, tolerance, names, origins, plan, task, randomize, support,
                 layouts):
  """Checks every object the plan picks, every goal it places on, where everything starts
  and the plan's path through `layouts`, in the physics' start pose."""
  for obj in plan.objects():
    checks.check_grasp(physics, params.grasp, origins(obj), obj)
    checks.check_clearances(params, physics, origins(obj), obj)
  for goal in plan.goals():
    if goal == model.GOAL_SITE and support is not None:
      top = physics.body_position(support)[2] + physics.object_half_size(support)
      checks.check_goal_supported(physics, top, names, f'the top of {support}')
    else:
      checks.check_goal_supported(physics, 0.0, names, goal=goal)
  if not randomize:
    _check_goals_apart(physics, tolerance, plan.placements)
  overlaps.check_starts(physics, origins)
  overlaps.check_goals(physics, plan, origins, randomize)
  overlaps.check_positions(physics, plan)
  checks.check_plan_reachable(task.solver, params, physics, names, plan)
  if randomize:
    obstacles.check_region(physics, scenes.scene_points())
  obstacles.check_start(physics, support)
  obstacles.check_plan(physics, params, layouts, plan)
  if isinstance(task, agent_place.AgentPickPlace):
    expert_routes.check_routes(plan, params, layouts, physics.end_effector_position())


def _layouts(physics, plan, randomize, separation):
  """The `geometry.Layout`s the plan is checked through: the scene as it starts, or for a
  randomised one its region's (`scenes.random_layouts`)."""
  if randomize:
    return scenes.random_layouts(physics, plan, separation)
  return [geometry.layout(physics, plan)]


def _check_variation(variation, randomize):
  """Refuses a scene that varies a start or a goal per episode in a randomised task, which
  draws them itself."""
  if not randomize:
    return
  for composer in variation.composers:
    if set(composer.changes) & {'object_xy', 'goal'}:
      raise errors.InvalidParameterError(
          f'{composer!r} varies a start or a goal per episode, which randomize=True draws'
          ' itself: give one or the other', parameter='randomize', value=randomize)


@contextlib.contextmanager
def _at_corner(physics, task, corner, values):
  """Puts the scene at `corner` (fixed composers of its variation; None: as it is) and the arm
  at its start pose for the checks in the block, whose errors then name `values`; restores
  the scene's nominal values after."""
  variation = physics.variation
  if corner is not None:
    variation.apply(physics, corner)
    physics.reset()
  _start(physics, task)
  try:
    yield
  except errors.Cx4Error as error:
    if not values:
      raise
    at = ', '.join(f'{label} = {value:g}' for label, value in values.items())
    renamed = copy.copy(error)
    renamed.args = (f'at the end of the scene\'s range where {at}: {error}',)
    raise renamed from None
  finally:
    if corner is not None:
      variation.apply(physics, variation.nominal())
      physics.reset()
      _start(physics, task)


def _start(physics, task):
  """Puts the arm at its start pose, the fingers open as the task approaches."""
  common.start_arm(physics, physics.home_arm_pose(), task.open_width(physics))
  physics.forward()
