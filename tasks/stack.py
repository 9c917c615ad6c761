"""`stack`: build a tower, setting each cube on top of the one before.

Made of the public pieces only: the pick-and-place scene's composers, a lower
cube (`add_object`) at the goal with the goal on its top face (`place_goal`),
more cubes to stack (`add_object`, `cubes=` 3 or more), a profile, and a plan:
`pick() + place()` for two cubes (the chapter's state machine), then for each
further cube `retreat() + pick(cube) + place(cube, on=the cube below)`.
Success: every cube rests, released, centred on the one below within half the
lower cube's half-size (for three cubes or more, half the upper cubes'; its
centre of mass then lies well inside the supporting face) and at its resting
height within 3 mm.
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
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import pick_place_env
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes
from cx4_suite.tasks import several_cubes
from cx4_suite.tasks import time_limits

BASE = 'base_cube'  # the lower cube's body
BASE_CUBE_XY = model.GOAL_XY  # m, where the lower cube stands: the scene's goal
HEIGHT_TOLERANCE = 0.003  # m
# Per grasp: the top cube's and the lower cube's half-sizes (m); the top cube is the one
# `pick_place` (weld) or `pick_place_friction` carries, gripped as they grip it.
CUBES = {grasp: (grasps.object_half(grasp), lower)
         for grasp, lower in (('weld', 0.0125), ('friction', 0.025))}
CARRY_HEIGHT = 0.10  # m: the lower cube raises the goal, so the carry is lower than 0.12
MAX_CUBES = 4
# Where the third and fourth cubes start: on the scene's ring about the base, 0.335 m out.
EXTRA_CUBE_XY = ((0.145, 0.15), several_cubes.RING_CUBE_XY)
# m the tool rises after each release before fetching the next cube, per grasp: from
# pick_place's 0.08 m the way down to the next 4.6 cm friction cube clipped the tower on 3 of
# seeds 0-49 (randomised, three cubes); from 0.15 m, none.
RETREAT_HEIGHTS = {'weld': several_cubes.RETREAT_HEIGHT, 'friction': 0.15}
# What the load-time checks call the scene facts the task fixes: a scene composer may change
# them (and is then named instead); the grasp height is the task's own.
ORIGINS = dict(object_xy="the top cube's start (place_object in scene)",
               goal=f'the top of {BASE}',
               object_half="the top cube's half-size (resize_object in scene)",
               finger_travel='the finger travel (limit_finger_travel in scene)',
               grasp_height=None)


def stack(profile='trapezoid', grasp='weld', cubes=2, controller='scripted', action='joint',
          reward='dense', terminate_on_success=True, randomize=False, scene=(),
          settle_time=manipulation.SETTLE_TIME, time_limit=None, random=None,
          environment_kwargs=None):
  """Returns the stacking task: a tower of `cubes` cubes, weld or friction grasp.

  Args:
    profile: the profile of every motion, a name of `trajectory.PROFILES` other than 'step'.
    grasp: 'weld' (1.5 cm cubes onto a 2.5 cm one) or 'friction' (4.6 cm onto 5 cm).
    cubes: the tower's height in cubes, 2 to MAX_CUBES; the third and fourth start at
      EXTRA_CUBE_XY and are named `cube_3`, `cube_4`.
    controller, action, reward, terminate_on_success, randomize: as for `pick_place`;
      a randomised goal carries the lower cube with it.
    scene: composers (or their dicts) applied after the task's own.
    settle_time, time_limit: s, whole numbers of 0.02 s control steps; time_limit None
      is the controller's default, as for `pick_place`; past two cubes, as for `sort`.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  validation.choice('grasp', grasp, tuple(grasp_lib.GRASPS))
  cubes = validation.integer('cubes', cubes, 2, MAX_CUBES)
  top, lower = CUBES[grasp]
  settings = grasps.settings(grasp)
  edits = pick_place.scene_edits(
      grasp, top, composers.CHAPTER_OBJECT_XY, None, composers.CHAPTER_FINGER_TRAVEL,
      composers.CHAPTER_ARM_KP, settings['finger_kp'], settings['friction'])
  edits += [composers.add_object(BASE, lower, BASE_CUBE_XY),
            composers.place_goal((*BASE_CUBE_XY, 2 * lower))]
  names = [f'cube_{k}' for k in range(3, cubes + 1)]
  edits += [composers.add_object(name, top, xy, **grasps.object_contacts(grasp))
            for name, xy in zip(names, EXTRA_CUBE_XY)]
  plan = tower_plan(names, RETREAT_HEIGHTS[grasp])
  user_scene = composers.resolve(scene)
  physics = common.build_physics(edits, user_scene)
  params = fsm.PickPlaceParams(profile=profile, grasp=grasp, carry_height=CARRY_HEIGHT,
                               grasp_height=settings['grasp_height'])
  tolerance = rewards.Tolerance(xy=(lower if cubes == 2 else top) / 2, z=HEIGHT_TOLERANCE)
  controller = validation.choice('controller', controller, pick_place.CONTROLLERS)
  # A randomised tower of two keeps pick_place's separation of its cube and the goal; a taller
  # one needs the room of the scenes of several cubes.
  separation = scenes.MIN_SEPARATION if cubes == 2 else several_cubes.SEPARATION
  return pick_place_env.build(
      physics, params, tolerance, checks.origins(user_scene, **ORIGINS), controller=controller,
      action=action, reward=reward, terminate_on_success=terminate_on_success,
      randomize=randomize, settle_time=time_limits.settle_time(settle_time),
      time_limit=time_limits.episode_time_limit(time_limit, controller, cubes - 1),
      random=random, environment_kwargs=environment_kwargs, support=BASE, plan=plan,
      separation=separation, scene=user_scene)


def tower_plan(names, retreat_height):
  """Returns the plan that sets the scene's object on the lower cube, then each cube of
  `names` on the one before, the tool rising `retreat_height` (m) after each release."""
  plan = plans.pick_and_place()
  below = model.OBJECT_BODY
  for name in names:
    plan += plans.retreat(retreat_height) + plans.pick(name) + plans.place(name, on=below)
    below = name
  return plan
