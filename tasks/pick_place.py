"""`pick_place`: the chapter's complete pick-and-place (21.5) as a dm_control task.

Scripted (the default), `before_step` runs the fourteen-state machine and the
action spec is empty. With `controller='agent'` an agent acts instead (see
`tasks.actions` and `tasks.rewards`); its packaged expert is not the machine but
`experts.PickPlaceExpert`, a controller that decides from the observation alone
(see `tasks.experts`).

The scene parameters (`object_half`, `object_xy`, `goal`, `finger_travel`,
`kp`, `finger_kp`, `friction`) are shorthands for composers, applied before the
user's own `scene`; the defaults are the chapter's 21.5 composition.
"""

from cx4_suite import composers
from cx4_suite import fsm
from cx4_suite import grasp as grasp_lib
from cx4_suite import model
from cx4_suite import plans
from cx4_suite import validation
from cx4_suite.tasks import checks
from cx4_suite.tasks import common
from cx4_suite.tasks import grasps
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import pick_place_env
from cx4_suite.tasks import scenes
from cx4_suite.tasks import time_limits

CONTROLLERS = ('scripted', 'agent')
_PARAMS = fsm.PickPlaceParams()  # the chapter's motion parameters, the defaults below

def pick_place(profile=_PARAMS.profile, grasp=_PARAMS.grasp, controller='scripted',
               action='joint', reward='dense', terminate_on_success=True, randomize=False,
               scene=(), object_half=composers.CHAPTER_OBJECT_HALF,
               object_xy=composers.CHAPTER_OBJECT_XY, goal=None,
               finger_travel=composers.CHAPTER_FINGER_TRAVEL, kp=composers.CHAPTER_ARM_KP,
               finger_kp=model.FINGER_KP, friction=model.PAD_FRICTION[0], v_max=_PARAMS.v_max,
               a_max=_PARAMS.a_max, j_max=_PARAMS.j_max, approach_height=_PARAMS.approach_height,
               grasp_height=_PARAMS.grasp_height, lift_height=_PARAMS.lift_height,
               carry_height=_PARAMS.carry_height, dwell=_PARAMS.dwell,
               grip_time=_PARAMS.grip_time, settle_time=manipulation.SETTLE_TIME,
               time_limit=None, random=None, environment_kwargs=None):
  """Returns the chapter's pick-and-place: a 1.5 cm cube carried 0.30 m with a weld grasp.

  Over 60 lines for its 28 parameters' documentation; the body is a dozen statements.

  Args:
    profile: the profile of every motion, a name of `trajectory.PROFILES` other than
      'step' (a LIFT of one control step cannot show the object rising with the gripper).
    grasp: 'weld' (the chapter's) or 'friction' (no weld: the fingers squeeze the
      object, which must then be wider than the closed gap and narrower than the
      open one by 2 mm).
    controller: 'scripted' (the state machine drives the arm) or 'agent'.
    action: the agent's action mode, 'joint' or 'ee_delta' (see `tasks.actions`).
    reward: the agent's reward, 'dense' (staged) or 'sparse' (see `tasks.rewards`).
    terminate_on_success: whether an agent's episode ends once it succeeds.
    randomize: draw the object's start (and yaw) and the goal every episode from
      the ring sector `scenes.SCENE_RADIUS` x `SCENE_ANGLE`, with `random`;
      they then replace `object_xy` and `goal`.
    scene: composers (or their dicts) applied after the ones below.
    object_half: the cube's half-size (m): `resize_object(object_half)`.
    object_xy: the cube's start on the floor (m): `place_object(object_xy)`.
    goal: None for the scene's goal on the floor, or `place_goal(goal)` (m).
    finger_travel: each finger's travel (m), also the opening the gripper
      approaches with: `limit_finger_travel(finger_travel)`.
    kp: position gain of the six arm servos (N m/rad): `set_arm_kp(kp)`.
    finger_kp: position gain of the finger servos (N/m): `set_finger_kp(finger_kp)`.
    friction: sliding friction of the finger pads and the object.
    v_max, a_max, j_max: speed (m/s), acceleration (m/s^2) and jerk (m/s^3) limits
      of every motion, within `motion.V_MAX_RANGE`, `A_MAX_RANGE` and `J_MAX_RANGE`
      (0.01-2 m/s, 0.05-50 m/s^2, 0.5-5000 m/s^3).
    approach_height, grasp_height, lift_height, carry_height: the state machine's
      heights (m), see `fsm.PickPlaceParams`.
    dwell: length of each dwell (s). grip_time: to close or open the gripper (s).
      Both are whole numbers of 0.02 s control steps.
    settle_time: time after DONE before a scripted episode ends and is judged (s).
    time_limit: episode length limit (s); a scripted plan must fit in it. None: the
      controller's default, `time_limits.TIME_LIMIT` (30 s) scripted, `AGENT_TIME_LIMIT`
      (12 s) agent.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment` (flat_observation, legacy_step).

  Raises:
    InvalidParameterError: a value out of its range, or a plan that cannot succeed.
    InfeasibleGraspError: an object the gripper cannot close on.
    UnreachableTargetError: an object or goal the arm cannot reach top-down.
  """
  controller = validation.choice('controller', controller, CONTROLLERS)
  params = fsm.PickPlaceParams(
      profile=profile, grasp=grasp, v_max=v_max, a_max=a_max, j_max=j_max,
      approach_height=approach_height, grasp_height=grasp_height, lift_height=lift_height,
      carry_height=carry_height, dwell=common.duration('dwell', dwell, 10.0, allow_zero=True),
      grip_time=common.duration('grip_time', grip_time, 10.0))
  edits = scene_edits(params.grasp, object_half, object_xy, goal, finger_travel, kp, finger_kp,
                      friction)
  user_scene = composers.resolve(scene)
  physics = common.build_physics(edits, user_scene)
  names = checks.origins(user_scene)
  return pick_place_env.build(
      physics, params, manipulation.TOLERANCE, names, controller=controller, action=action,
      reward=reward, terminate_on_success=terminate_on_success, randomize=randomize,
      settle_time=time_limits.settle_time(settle_time),
      time_limit=time_limits.episode_time_limit(time_limit, controller), random=random,
      environment_kwargs=environment_kwargs, scene=user_scene)


def scene_edits(grasp, object_half, object_xy, goal, finger_travel, kp, finger_kp, friction):
  """Returns the composers of the scene shorthands, each checked under its own name."""
  with validation.renamed('object_half'):
    edits = [composers.resize_object(object_half)]
  with validation.renamed('object_xy'):
    edits.append(composers.place_object(object_xy))
  if goal is not None:
    with validation.renamed('goal'):
      edits.append(composers.place_goal(goal))
  with validation.renamed('finger_travel'):
    edits.append(composers.limit_finger_travel(finger_travel))
  with validation.renamed('kp'):
    edits.append(composers.set_arm_kp(kp))
  with validation.renamed('finger_kp'):
    edits.append(composers.set_finger_kp(finger_kp))
  with validation.renamed('friction'):
    edits.append(composers.set_grasp_contacts(friction, **grasps.pad_contacts(grasp)))
  if grasp == 'friction':
    edits.append(composers.set_contact_solver(**grasps.FRICTION_SOLVER))
  return edits


pick_place_friction = common.variant(
    pick_place, 'pick_place_friction',
    'Returns pick-and-place with a real friction grasp of a 4.6 cm cube: no weld.',
    fixed=('grasp',), grasp='friction', **grasps.FRICTION_SETTINGS)


def plan_task(plan, scene=(), grasp=_PARAMS.grasp, profile=_PARAMS.profile,
              controller='scripted', action='joint', reward='dense', terminate_on_success=True,
              randomize=False, separation=scenes.MIN_SEPARATION,
              settle_time=manipulation.SETTLE_TIME, time_limit=None, random=None,
              environment_kwargs=None, edits=()):
  """Returns the environment of `plan` (a `plans.Plan`) in the pick-and-place scene.

  The scene is the chapter's (`pick_place`'s defaults; for grasp='friction',
  `pick_place_friction`'s 4.6 cm cube and squeeze) changed by `scene`, which adds
  the plan's other objects and goals (`add_object`, `add_goal`). Every object the
  plan picks and every goal it places on is checked at load (grasp, clearances,
  reach, obstacles, time), success needs each placement to rest released on its
  target in turn, and with controller='agent' the agent places them in order
  (`agent_place.AgentPlaceSequence`, the packaged expert included).

  Args:
    plan: the plan, e.g. `pick() + place() + retreat() + pick('red') + place('red', 'bin')`,
      or its `to_dict()` list.
    scene: composers (or their dicts) applied after the chapter's.
    grasp, profile, controller, action, reward, terminate_on_success, randomize,
      settle_time, random, environment_kwargs: as for `pick_place`.
    separation: m between every two objects and goals of a randomised scene.
    time_limit: s; None is the controller's default (`time_limits.episode_time_limit`).
    edits: a task's own composers, applied before `scene` (which errors then name as the
      user's `scene[i]`).
  """
  validation.choice('grasp', grasp, tuple(grasp_lib.GRASPS))
  settings = grasps.settings(grasp)
  controller = validation.choice('controller', controller, CONTROLLERS)
  if not isinstance(plan, plans.Plan):
    plan = plans.from_dict(plan)  # a plan as a sweep's record keeps it: its to_dict() list
  edits = scene_edits(grasp, settings['object_half'], composers.CHAPTER_OBJECT_XY, None,
                      composers.CHAPTER_FINGER_TRAVEL, composers.CHAPTER_ARM_KP,
                      settings['finger_kp'], settings['friction']) + list(edits)
  user_scene = composers.resolve(scene)
  physics = common.build_physics(edits, user_scene)
  params = fsm.PickPlaceParams(profile=profile, grasp=grasp,
                               grasp_height=settings['grasp_height'])
  return pick_place_env.build(
      physics, params, manipulation.TOLERANCE, checks.origins(user_scene), controller=controller,
      action=action, reward=reward, terminate_on_success=terminate_on_success,
      randomize=randomize, settle_time=time_limits.settle_time(settle_time),
      time_limit=time_limits.episode_time_limit(time_limit, controller, len(plan.placements)),
      random=random, environment_kwargs=environment_kwargs, plan=plan, separation=separation,
      scene=user_scene)
