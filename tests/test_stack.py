"""The stack task: one cube set on top of another, made of public pieces only."""

import numpy as np
import pytest

import cx4_suite
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import fsm
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import grasps
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import stack


@pytest.fixture(scope='module', params=['weld', 'friction'])
def stacked(request):
  env = suite.load('cx4', 'stack', task_kwargs={'grasp': request.param})
  result = evaluation.run_episode(env)
  return request.param, env, result


def test_the_scripted_stack_succeeds_through_the_fourteen_states(stacked):
  _, env, result = stacked
  assert result.success, result.metrics
  assert result.metrics['states'].split(',') == list(fsm.STATES)


def test_the_top_cube_rests_centred_on_the_lower_one(stacked):
  grasp, env, _ = stacked
  top, lower = stack.CUBES[grasp]
  physics = env.physics
  base = physics.body_position(stack.BASE)
  cube = physics.object_position()
  assert np.hypot(*(cube - base)[:2]) < lower / 2  # the stated tolerance
  assert cube[2] - base[2] == pytest.approx(lower + top, abs=stack.HEIGHT_TOLERANCE)
  assert physics.object_speed() < 0.01 and not physics.weld_active()
  np.testing.assert_allclose(base, [*stack.BASE_CUBE_XY, lower], atol=5e-4)  # the base never moved


def test_a_cube_set_down_beside_the_base_is_not_a_success():
  env = suite.load('cx4', 'stack', task_kwargs={'controller': 'agent'})
  env.reset()
  physics = env.physics
  beside = physics.body_position(stack.BASE) + [0.04, 0.0, 0.0]
  beside[2] = physics.object_half_size()
  physics.set_object_pose(beside, 0.0)
  physics.forward()
  physics.step(200)
  assert not env.task.placed(physics)
  assert env.task.failure_reason(physics).startswith('off_goal: the object rests 0.04')


def test_randomised_stacks_carry_the_lower_cube_with_the_goal():
  env = suite.load('cx4', 'stack', task_kwargs={'randomize': True, 'random': 11})
  env.reset()
  physics = env.physics
  base = physics.body_position(stack.BASE)
  goal = physics.goal_position()
  np.testing.assert_allclose(goal[:2], base[:2])
  assert goal[2] == pytest.approx(2 * stack.CUBES['weld'][1])
  assert np.linalg.norm(physics.object_position()[:2] - goal[:2]) >= 0.15


@pytest.mark.slow
@pytest.mark.parametrize('grasp', ['weld', 'friction'])
def test_randomised_scripted_stacks_succeed(grasp):
  results = evaluation.evaluate('stack', {'grasp': grasp, 'randomize': True}, episodes=4,
                                seed=20)
  assert all(result.success for result in results), [r.metrics for r in results]


def test_a_stack_is_made_of_public_composers():
  edits = stack.pick_place.scene_edits('weld', 0.0075, (0.18, 0.3), None, 0.012, 3200.0,
                                       200.0, 1.0)
  # Each is a registered composer that a user could have written as a dict.
  assert all(composers.from_dict(edit.to_dict()) == edit for edit in edits)
  env = suite.load('cx4', 'stack', task_kwargs={'scene': [composers.set_object_mass(0.02)]})
  assert env.physics.model.body('target_object').mass[0] == pytest.approx(0.02)


def test_a_stack_the_fingers_cannot_close_on_is_refused():
  with pytest.raises(errors.InfeasibleGraspError, match='friction grasp'):
    suite.load('cx4', 'stack', task_kwargs={
        'grasp': 'friction', 'scene': [composers.resize_object(0.01)]})
  with pytest.raises(errors.InvalidParameterError, match="grasp must be one of 'weld', 'friction'"):
    suite.load('cx4', 'stack', task_kwargs={'grasp': 'glue'})


UNSTACK = plans.pick('red') + plans.place('red')  # the top cube of a tower onto the goal


def _unstack(**kwargs):
  scene = [composers.add_object('red', 0.0075, on='target_object',
                                **grasps.object_contacts('weld'))]
  return pick_place.plan_task(UNSTACK, scene, **kwargs)


def test_a_tower_is_unstacked_and_a_randomised_one_moves_together():
  assert evaluation.run_episode(_unstack()).success
  env = _unstack(randomize=True, random=3)
  for _ in range(3):
    env.reset()
    bottom, top = env.physics.object_position(), env.physics.object_position('red')
    np.testing.assert_array_equal(top[:2], bottom[:2])
    assert top[2] == pytest.approx(bottom[2] + 2 * 0.0075)
    np.testing.assert_allclose(env.physics.object_quaternion('red'),
                               env.physics.object_quaternion())


@pytest.mark.slow
@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_the_expert_unstacks_randomised_towers(action):
  env = _unstack(controller='agent', action=action, randomize=True, random=1)
  results = [evaluation.run_episode(env, cx4_suite.expert_policy(env)) for _ in range(10)]
  assert all(result.success for result in results), [r.metrics['failure_reason'] for r in results]


def test_a_tower_knocked_over_names_the_cube_that_moved_and_what_was_being_placed():
  """The lowest cube of a three-cube tower is pushed off the base while the third is carried:
  the failure names it, when it was found moved and which cube was being placed then."""
  env = suite.load('cx4', 'stack', task_kwargs={'cubes': 3})
  time_step = env.reset()
  pushed = False
  while not time_step.last():
    if not pushed and env.task.state == 'MOVE' and env.physics.weld_active('cube_3'):
      xyz = env.physics.object_position()
      env.physics.set_object_pose(xyz + [0.06, 0.0, 0.0], 0.0)
      pushed = True
    time_step = env.step(np.zeros(0))
  reason = env.task.episode_metrics(env.physics)['failure_reason']
  assert pushed and reason.startswith('off_goal: the object rests'), reason
  assert "from the goal horizontally" in reason
  assert "found moved at" in reason and "while 'cube_3' was placed" in reason
  top = [index for index, (_, _, on) in enumerate(env.task.placements) if on is not None]
  assert top == [1]


@pytest.mark.slow
@pytest.mark.parametrize('seed', [1, 32, 46])
def test_a_friction_tower_of_three_is_not_knocked_by_the_way_to_its_next_cube(seed):
  """Seeds on which the tool, rising only 0.08 m after a release, clipped the tower on its way
  down to the third 4.6 cm cube (it rises 0.15 m under a friction grasp)."""
  result, = evaluation.evaluate('stack', {'cubes': 3, 'grasp': 'friction', 'randomize': True},
                                episodes=1, seed=seed)
  assert result.success, result.metrics['failure_reason']
