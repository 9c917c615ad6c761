"""Several named objects and goals: the physics by name, the sort task and towers of three."""

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import sort
from cx4_suite.tasks import stack


def _place(task, physics, name, xyz):
  """Sets object `name` down at `xyz`, at rest, and lets the task see it as after a step."""
  physics.set_object_pose(xyz, 0.0, name)
  physics.data.qvel[:] = 0.0
  physics.forward()
  task.after_step(physics)


def test_sort_succeeds_only_once_every_cube_rests_on_its_own_goal():
  env = suite.load('cx4', 'sort', task_kwargs={'controller': 'agent'})
  env.reset()
  physics, task = env.physics, env.task
  half = physics.object_half_size('cube_2')
  _place(task, physics, None, [*physics.goal_position()[:2], half])
  assert task.placements_done(physics) == [True, False]
  assert task.current_facts(physics)[0] == 1 and not task.success(physics)
  observation = task.get_observation(physics)
  np.testing.assert_array_equal(observation['objects_placed'], [1.0, 0.0])
  np.testing.assert_allclose(observation['object_position'], physics.object_position('cube_2'))
  reward = task.get_reward(physics)
  # (1 + r) / 2 for one of two placed, the second not yet held, paid one less (termination).
  assert -0.5 <= reward < 0.0
  _place(task, physics, 'cube_2', [*physics.goal_position('goal_2')[:2], half])
  assert task.placements_done(physics) == [True, True] and task.success(physics)
  _place(task, physics, None, [*physics.goal_position('goal_2')[:2] + [0.0, 0.08], half])
  assert task.placements_done(physics) == [False, True] and not task.success(physics)
  assert task.current_facts(physics)[0] == 0


@pytest.mark.parametrize('kwargs, message', [
    ({'objects': 1}, 'objects must be an integer >= 2 and at most 3'),
    ({'objects': 4}, 'objects must be an integer >= 2 and at most 3'),
    ({'grasp': 'glue'}, "grasp must be one of 'weld', 'friction'"),
])
def test_a_sort_of_the_wrong_size_is_refused(kwargs, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    suite.load('cx4', 'sort', task_kwargs=kwargs)


@pytest.mark.parametrize('cubes', [1, 5, 2.0, True])
def test_a_tower_of_the_wrong_height_is_refused(cubes):
  with pytest.raises(errors.InvalidParameterError, match='cubes must be an integer >= 2'):
    suite.load('cx4', 'stack', task_kwargs={'cubes': cubes})


def test_every_goal_a_plan_uses_is_checked_at_load_naming_it():
  plan = plans.pick_and_place() + plans.retreat() + plans.pick('red') + plans.place('red', 'far')
  scene = [composers.add_object('red', 0.0075, (0.2466, 0.3903)),
           composers.add_goal('far', (0.9, 0.9, 0.0))]
  with pytest.raises(errors.UnreachableTargetError, match="goal 'far'"):
    pick_place.plan_task(plan, scene)
  floating = [scene[0], composers.add_goal('far', (0.2466, -0.0903, 0.05))]
  with pytest.raises(errors.InvalidParameterError, match="goal 'far'.*must lie on the floor"):
    pick_place.plan_task(plan, floating)


def test_every_object_a_plan_picks_is_checked_for_the_grasp_naming_it():
  plan = (plans.pick_and_place() + plans.retreat() + plans.pick('big')
          + plans.place('big', 'bin'))
  scene = [composers.add_object('big', 0.04, (0.2466, 0.3903)),
           composers.add_goal('bin', (0.2466, -0.0903, 0.0))]
  with pytest.raises(errors.InfeasibleGraspError, match="object 'big' half_size"):
    pick_place.plan_task(plan, scene)


@pytest.mark.slow
@pytest.mark.parametrize('grasp', ['weld', 'friction'])
def test_the_scripted_sort_puts_each_cube_on_its_own_goal(grasp):
  env = suite.load('cx4', 'sort', task_kwargs={'grasp': grasp})
  result = evaluation.run_episode(env)
  assert result.success, result.metrics
  physics = env.physics
  for name, goal in (('target_object', 'goal_position'), ('cube_2', 'goal_2')):
    offset = physics.object_position(name) - physics.goal_position(goal)
    assert np.hypot(*offset[:2]) < 0.005
    assert offset[2] == pytest.approx(physics.object_half_size(name), abs=0.003)
  assert result.metrics['states'].split(',') == list(plans.pick_and_place().states[:-1]) + [
      'RETREAT'] + list(plans.pick_and_place().states)


@pytest.mark.slow
@pytest.mark.parametrize('grasp', ['weld', 'friction'])
def test_the_scripted_tower_of_three_stands_each_cube_on_the_one_below(grasp):
  env = suite.load('cx4', 'stack', task_kwargs={'grasp': grasp, 'cubes': 3})
  result = evaluation.run_episode(env)
  assert result.success, result.metrics
  physics = env.physics
  top, lower = stack.CUBES[grasp]
  base = physics.body_position(stack.BASE)
  middle, upper = physics.object_position(), physics.object_position('cube_3')
  assert np.hypot(*(middle - base)[:2]) < top / 2 and np.hypot(*(upper - middle)[:2]) < top / 2
  assert upper[2] - middle[2] == pytest.approx(2 * top, abs=stack.HEIGHT_TOLERANCE)


@pytest.mark.slow
@pytest.mark.parametrize('task, kwargs', [('sort', {}), ('sort', {'grasp': 'friction'}),
                                          ('stack', {'cubes': 3}),
                                          ('stack', {'cubes': 3, 'grasp': 'friction'})])
@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_the_expert_places_every_object_in_both_action_modes(task, kwargs, action):
  env = suite.load('cx4', task, task_kwargs={'controller': 'agent', 'action': action,
                                            'randomize': True, 'random': 11, **kwargs})
  result = evaluation.run_episode(env, 'expert')
  assert result.success, result.metrics
  assert all(env.task.placements_done(env.physics))


def test_sorts_plan_places_each_cube_on_its_own_goal_in_turn():
  env = suite.load('cx4', 'sort', task_kwargs={'objects': 3})
  assert env.task.plan.placements == (('target_object', 'goal_position', None),
                                      ('cube_2', 'goal_2', None), ('cube_3', 'goal_3', None))
  for k in (2, 3):
    np.testing.assert_allclose(env.physics.goal_position(f'goal_{k}'), sort.GOAL_XYZ[k - 1])


def test_the_scripted_reward_counts_every_object_on_its_goal():
  env = suite.load('cx4', 'sort')
  env.reset()
  physics, task = env.physics, env.task
  half = physics.object_half_size('cube_2')
  start = task.get_reward(physics)
  physics.set_object_pose([*physics.goal_position()[:2], half], 0.0)
  physics.forward()
  one = task.get_reward(physics)
  physics.set_object_pose([*physics.goal_position('goal_2')[:2], half], 0.0, 'cube_2')
  physics.forward()
  assert start < one < task.get_reward(physics) == pytest.approx(1.0)
  assert 0.5 <= one < 0.55  # one of two placed, the other 0.48 m from its goal
