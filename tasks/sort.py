"""`sort`: carry two or more cubes, each to a goal of its own, one after another.

Made of the public pieces only: a cube (`add_object`) and a goal (`add_goal`)
for each object past the scene's own, and the plan
`pick() + place() + retreat() + pick('cube_2') + place('cube_2', 'goal_2') ...`,
run by `pick_place.plan_task`. Object k starts at OBJECT_XY[k] and belongs on
GOAL_XYZ[k]: the scene's `target_object` on its `goal_position`, then `cube_2`
on `goal_2`, `cube_3` on `goal_3`. Success: every cube rests, released, on its
own goal within the chapter's 3 cm and 5 mm, and nothing touched an obstacle.
"""

from cx4_suite import composers
from cx4_suite import grasp as grasp_lib
from cx4_suite import plans
from cx4_suite import validation
from cx4_suite.tasks import grasps
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import several_cubes
from cx4_suite.tasks import time_limits

MAX_OBJECTS = 3
# On the scene's ring about the base, 0.335 m out: the objects on one side, their goals
# mirrored on the other; the first of each is the scene's own.
OBJECT_XY = (composers.CHAPTER_OBJECT_XY, several_cubes.RING_CUBE_XY, (0.1455, 0.2003))
GOAL_XYZ = (None, (0.2466, -0.0903, 0.0), (0.1455, 0.0997, 0.0))  # None: the scene's goal
COLOURS = ((0.85, 0.45, 0.15), (0.3, 0.7, 0.3))  # of cube_2 and goal_2, cube_3 and goal_3


def sort(objects=2, profile='trapezoid', grasp='weld', controller='scripted', action='joint',
         reward='dense', terminate_on_success=True, randomize=False, scene=(),
         settle_time=manipulation.SETTLE_TIME, time_limit=None, random=None,
         environment_kwargs=None):
  """Returns the sorting task: `objects` cubes, each carried to its own goal in turn.

  Args:
    objects: how many cubes, 2 to MAX_OBJECTS.
    profile: the profile of every motion, a name of `trajectory.PROFILES` other than 'step'.
    grasp: 'weld' (1.5 cm cubes) or 'friction' (4.6 cm cubes, no weld).
    controller, action, reward, terminate_on_success, randomize: as for `pick_place`;
      randomised, every cube and goal is drawn at least `several_cubes.SEPARATION` apart.
    scene: composers (or their dicts) applied after the task's own.
    settle_time, time_limit: s, whole numbers of 0.02 s control steps; time_limit None
      is the controller's default: `time_limits.SEQUENCE_TIME_LIMIT` (scripted) or
      `AGENT_TIME_LIMIT` (agent) for each cube.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.
  """
  objects = validation.integer('objects', objects, 2, MAX_OBJECTS)
  validation.choice('grasp', grasp, tuple(grasp_lib.GRASPS))
  half = grasps.object_half(grasp)
  edits, plan = [], plans.pick_and_place()
  for k in range(1, objects):
    cube, goal = f'cube_{k + 1}', f'goal_{k + 1}'
    edits += [composers.add_object(cube, half, OBJECT_XY[k], rgba=(*COLOURS[k - 1], 1.0),
                                   **grasps.object_contacts(grasp)),
              composers.add_goal(goal, GOAL_XYZ[k], rgba=(*COLOURS[k - 1], 0.5))]
    plan += (plans.retreat(several_cubes.RETREAT_HEIGHT) + plans.pick(cube)
             + plans.place(cube, goal))
  return pick_place.plan_task(
      plan, scene, edits=edits, grasp=grasp, profile=profile,
      controller=controller, action=action, reward=reward,
      terminate_on_success=terminate_on_success, randomize=randomize,
      separation=several_cubes.SEPARATION,
      settle_time=settle_time, time_limit=time_limit, random=random,
      environment_kwargs=environment_kwargs)


# s, as gym reads them: the scripted and the agent's time limits of the default two cubes
sort.default_time_limit = time_limits.episode_time_limit(None, 'scripted', 2)
sort.agent_time_limit = time_limits.episode_time_limit(None, 'agent', 2)
