"""The pick-and-place environment: its plan checked at load, its task scripted or an agent's.

`build` is what `pick_place`, `plan_task` and `stack` end in: it checks the
parameters, every object the plan picks and every goal it places on (grasp,
clearances, reach, obstacles, time: `tasks.checks`, `tasks.obstacles`), then
makes the `control.Environment` of a `scripted_place.ScriptedPickPlace` or of
an `agent_place.AgentPickPlace` (`AgentPlaceSequence` for several placements).
"""

import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import plans
from cx4_suite import validation
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import agent_place
from cx4_suite.tasks import checks
from cx4_suite.tasks import common
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import obstacles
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
          plan=None, separation=scenes.MIN_SEPARATION):
  """Checks the plan on `physics` and returns the pick-and-place environment.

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

  Raises:
    InfeasibleGraspError, InvalidParameterError, UnreachableTargetError: for a
      plan that cannot succeed (see `tasks.checks`).
  """
  plan = plans.pick_and_place() if plan is None else plan
  validation.choice('action', action, actions_lib.MODES)
  validation.choice('reward', reward, rewards.REWARDS)
  terminate_on_success = validation.boolean('terminate_on_success', terminate_on_success)
  if controller == 'scripted':
    _check_agent_only(action=(action, 'joint'), reward=(reward, 'dense'),
                      terminate_on_success=(terminate_on_success, True))
  randomize = validation.boolean('randomize', randomize)
  common.check_environment_kwargs(environment_kwargs)
  for obj in plan.objects():
    origin = names if obj == model.OBJECT_BODY else checks.object_origins(obj)
    checks.check_grasp(physics, params.grasp, origin, obj)
    checks.check_clearances(params, physics, origin, obj)
  checks.check_lift(params, common.CONTROL_TIMESTEP)
  for goal in plan.goals():
    if goal == model.GOAL_SITE and support is not None:
      top = physics.body_position(support)[2] + physics.model.geom_size[
          physics.model.name2id(f'{support}_geom', 'geom')][2]
      checks.check_goal_supported(physics, top, names, f'the top of {support}')
    else:
      checks.check_goal_supported(physics, 0.0, names, goal=goal)
  placements = plan.placements
  if not randomize:
    _check_goals_apart(physics, tolerance, placements)
  kinds = dict(randomize=randomize, support=support, random=random, plan=plan,
               separation=separation)
  if controller == 'scripted':
    task = scripted_place.ScriptedPickPlace(params, tolerance, settle_time=settle_time, **kinds)
  elif len(placements) == 1:
    task = agent_place.AgentPickPlace(params, tolerance, action, reward, terminate_on_success, **kinds)
  else:
    task = agent_place.AgentPlaceSequence(params, tolerance, action, reward, terminate_on_success, **kinds)
  env = common.environment(physics, task, time_limit, environment_kwargs)
  common.start_arm(physics, physics.home_arm_pose(), task.open_width(physics))
  physics.forward()
  checks.check_plan_reachable(task.solver, params, physics, names, plan)
  layouts = [plans.layout(physics, plan)]
  if randomize:
    layouts = scenes.random_layouts(physics, plan, separation)
    obstacles.check_region(physics, scenes.scene_points())
  obstacles.check_start(physics, support)
  obstacles.check_plan(physics, params, layouts, plan)
  if controller == 'scripted':
    checks.check_plan_time(params, physics, layouts, time_limit, settle_time,
                           common.CONTROL_TIMESTEP, plan)
  return env
