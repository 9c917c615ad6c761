"""What the pick-and-place tasks share (tasks/manipulation.py), judged on scenes set by hand:
where each object rests once placed, success and each failure reason's whole text, the
placements in order, an obstacle contact, and the metrics and observations."""

import numpy as np
import pytest

from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import rewards


def _resting(env, offset=(0.0, 0.0, 0.0), name=None, yaw=0.0):
  """Puts object `name` where it rests on its goal plus `offset` (m), still, fingers away."""
  physics = env.physics
  index = [obj for obj, _, _ in env.task.placements].index(
      name or env.task.placements[0][0])
  desired = env.task.facts(physics, index).desired
  physics.set_object_pose(np.add(desired, offset), yaw, name)
  physics.data.qvel[:] = 0.0
  physics.forward()


@pytest.fixture(name='pick_place')
def pick_place_env():
  """The agent's pick_place (the scripted one judges its machine's state too)."""
  env = suite.load('cx4', 'pick_place', task_kwargs={'random': 0, 'controller': 'agent'})
  env.reset()
  return env


def test_the_stated_numbers():
  assert manipulation.SETTLE_TIME == 3.0  # s, the chapter's 150 steps
  assert manipulation.TRACKING_LIMIT == 0.02  # m


def test_released_means_no_weld_and_no_pad():
  facts = manipulation.StepFacts(object=[0, 0, 0], desired=[0, 0, 0], tool=[0, 0, 0],
                                 contacts=(False, False), welded=False, speed=0.0, between=True)
  assert facts.released and facts.name == 'target_object'
  assert not facts._replace(welded=True).released
  assert not facts._replace(contacts=(True, False)).released
  assert not facts._replace(contacts=(False, True)).released


def test_an_object_rests_on_its_goal_or_on_the_object_it_goes_on():
  env = suite.load('cx4', 'stack', task_kwargs={'random': 0})
  env.reset()
  physics = env.physics
  for index, placement in enumerate(env.task.placements):
    obj, goal, on = placement
    desired = env.task.facts(physics, index).desired
    if on is None:
      expected = physics.goal_position(goal) + [0, 0, physics.object_half_size(obj)]
    else:
      expected = physics.object_position(on) + [
          0, 0, physics.object_half_size(on) + physics.object_half_size(obj)]
    np.testing.assert_allclose(desired, expected, atol=1e-12)
    assert type(desired) is list and len(desired) == 3


def test_an_object_resting_on_its_goal_succeeds_with_no_reason(pick_place):
  _resting(pick_place, (0.0299, 0.0, 0.0))
  task, physics = pick_place.task, pick_place.physics
  assert task.placed(physics) and task.released(physics)
  assert task.success(physics) and task.failure_reason(physics) == ''
  assert task.placements_done(physics) == [True]
  np.testing.assert_allclose(task.desired_position(physics),
                             physics.goal_position() + [0, 0, physics.object_half_size()])


def test_an_object_off_the_goal_says_by_how_much(pick_place):
  _resting(pick_place, (0.0301, 0.0, -0.002))
  task, physics = pick_place.task, pick_place.physics
  assert not task.success(physics) and not task.placed(physics)
  d_xy, dz = rewards.offsets(physics.object_position().tolist(),
                             task.desired_position(physics).tolist())
  assert task.failure_reason(physics) == (
      f'off_goal: the object rests {d_xy:.4f} m from the goal horizontally (allowed 0.03) and'
      f' {dz:+.4f} m from its resting height (allowed 0.005)')
  assert task.failure_reason(physics).startswith('off_goal: the object rests 0.0301 m')


def test_a_held_or_moving_object_is_not_a_success(pick_place):
  task, physics = pick_place.task, pick_place.physics
  _resting(pick_place)
  physics.activate_weld()
  assert not task.released(physics)
  assert task.failure_reason(physics) == 'not_released: the object is still held'
  physics.release_weld()
  dof = physics.object_ids().dof
  physics.data.qvel[dof:dof + 3] = [0.006, 0.008, 0.0]  # 1 cm/s: not at rest
  assert not task.success(physics)
  assert task.failure_reason(physics) == 'moving: the object still moves at 0.010 m/s'
  physics.data.qvel[dof:dof + 3] = [0.006, 0.0079, 0.0]
  assert task.success(physics)


def test_the_open_width_is_the_fingers_travel(pick_place):
  assert pick_place.task.open_width(pick_place.physics) == pytest.approx(0.012)


def test_several_placements_are_judged_in_order_and_a_moved_one_is_named():
  env = suite.load('cx4', 'sort', task_kwargs={'random': 0, 'controller': 'agent'})
  env.reset()
  task, physics = env.task, env.physics
  first, second = [obj for obj, _, _ in task.placements]
  assert task.several_placements
  assert task.current_facts(physics)[0] == 0
  _resting(env, name=first)
  assert task.placements_done(physics) == [True, False]
  assert task.current_facts(physics)[0] == 1
  assert not task.success(physics)
  _resting(env, name=second)
  assert task.placements_done(physics) == [True, True] and task.success(physics)
  _resting(env, (0.1, 0.0, 0.0), name=first)  # the first knocked off while the second was placed
  assert task.current_facts(physics)[0] == 0
  reason = task.failure_reason(physics)
  assert first == 'target_object'  # the scene's own object is 'the object'
  assert reason.startswith('off_goal: the object rests 0.1000 m from the goal')
  assert reason.endswith(f'; it had rested there, and was found moved at'
                         f' {physics.time():.2f} s, while {second!r} was placed')
  _resting(env, name=first)
  assert task.current_facts(physics)[0] == 1
  _resting(env, (0.1, 0.0, 0.0), name=second)
  assert task.failure_reason(physics).startswith(f'off_goal: object {second!r} rests 0.1000 m')
  assert not task.failure_reason(physics).endswith('was placed')


def test_a_touched_obstacle_fails_the_episode_naming_it(pick_place):
  scene_env = suite.load('cx4', 'pick_place', task_kwargs={
      'random': 0, 'controller': 'agent', 'scene': [
          {'composer': 'add_obstacle', 'geom': 'post', 'half_size': [0.01, 0.01, 0.06],
           'pos': [0.30, 0.45, 0.06]}]})
  scene_env.reset()
  task, physics = scene_env.task, scene_env.physics
  _resting(scene_env)
  task.watch_obstacles(physics)
  assert task.success(physics) and task.episode_metrics(physics)['obstacle_contacts'] == 0
  physics.set_object_pose([0.30, 0.45, 0.0075], 0.0)  # the cube against the post
  physics.forward()
  for _ in range(2):
    task.watch_obstacles(physics)
  touching = physics.obstacle_contacts()
  assert touching
  obstacle, other = (physics.model.id2name(geom, 'geom') for geom in touching[0])
  assert not task.success(physics)
  assert task.state is None  # an agent's task has no state to name
  assert task.failure_reason(physics) == (
      f'collision: {other} touched obstacle {obstacle!r} at {physics.time():.2f} s (2 control'
      ' steps in contact)')
  assert task.episode_metrics(physics)['obstacle_contacts'] == 2
  del pick_place


def test_metrics_and_the_scripted_observations(pick_place):
  task, physics = pick_place.task, pick_place.physics
  _resting(pick_place, (0.01, 0.0, 0.0))
  metrics = task.episode_metrics(physics)
  assert {'success', 'final_distance', 'failure_reason', 'obstacle_contacts'} <= set(metrics)
  assert metrics['success'] is True and metrics['failure_reason'] == ''
  assert metrics['final_distance'] == pytest.approx(physics.object_goal_distance())
  observed = task.scene_observations(physics)
  assert list(observed) == sorted(observed)
  np.testing.assert_allclose(observed['object_to_goal'],
                             physics.goal_position() - physics.object_position())
  assert observed['finger_opening'].shape == (1,)
  np.testing.assert_array_equal(observed['object_position'], physics.object_position())


def test_the_chapters_plan_is_the_default():
  assert suite.load('cx4', 'pick_place', task_kwargs={'random': 0}).task.plan == (
      plans.pick_and_place())


def test_a_placement_on_an_object_off_its_target_says_so():
  env = suite.load('cx4', 'stack', task_kwargs={'random': 0, 'controller': 'agent', 'cubes': 3})
  env.reset()
  task, physics = env.task, env.physics
  on_objects = [p for p in task.placements if p[2] is not None]
  assert on_objects, task.placements
  for placement in task.placements:
    _resting(env, name=placement[0])
  assert task.success(physics)
  obj, _, below = on_objects[-1]
  _resting(env, (0.02, 0.0, 0.0), name=obj)
  assert task.failure_reason(physics).startswith(
      f"off_goal: object {obj!r} rests 0.0200 m from its target, the top of {below!r},"
      ' horizontally (allowed')


def test_the_support_of_a_randomised_goal_moves_with_it():
  env = suite.load('cx4', 'stack', task_kwargs={'random': 0, 'controller': 'agent',
                                                'randomize': True})
  for _ in range(3):
    env.reset()
    physics = env.physics
    support = physics.object_position(env.task.support)
    np.testing.assert_allclose(support[:2], physics.goal_position()[:2], atol=1e-9)
    assert physics.goal_position()[2] == pytest.approx(
        2 * physics.object_half_size(env.task.support))


def test_each_episode_restores_the_goals_and_welds_and_draws_the_scene_again():
  from cx4_suite import composers  # pylint: disable=import-outside-toplevel
  from cx4_suite.distributions import Uniform  # pylint: disable=import-outside-toplevel
  env = suite.load('cx4', 'pick_place', task_kwargs={
      'random': 0, 'controller': 'agent',
      'scene': [composers.set_object_mass(Uniform(0.01, 0.05))]})
  env.reset()
  physics, task = env.physics, env.task
  goal = physics.goal_position()
  masses = [task.episode_metrics(physics)['set_object_mass.mass']]
  physics.set_goal_position(goal + [0.05, 0.0, 0.0])
  physics.activate_weld()
  env.reset()
  np.testing.assert_array_equal(physics.goal_position(), goal)
  assert not physics.weld_active()
  masses.append(task.episode_metrics(physics)['set_object_mass.mass'])
  assert all(0.01 <= mass <= 0.05 for mass in masses) and masses[0] != masses[1]
  body = physics.model.name2id('target_object', 'body')
  assert physics.model.body_mass[body] == pytest.approx(masses[1])
  np.testing.assert_allclose(task.start_tool, physics.end_effector_position())
  np.testing.assert_allclose(task.start_layout.object_position(), physics.object_position())


def test_a_scripted_collision_names_the_machines_state():
  env = suite.load('cx4', 'pick_place', task_kwargs={
      'random': 0, 'scene': [
          {'composer': 'add_obstacle', 'geom': 'post', 'half_size': [0.01, 0.01, 0.06],
           'pos': [0.30, 0.45, 0.06]}]})
  env.reset()
  task, physics = env.task, env.physics
  physics.set_object_pose([0.30, 0.45, 0.0075], 0.0)
  physics.forward()
  task.watch_obstacles(physics)
  other = physics.model.id2name(physics.obstacle_contacts()[0][1], 'geom')
  assert task.state == plans.APPROACH
  assert task.failure_reason(physics) == (
      f"collision: {other} touched obstacle 'post' in APPROACH at 0.00 s (1 control steps in"
      ' contact)')


def test_the_observations_are_the_physics_values_each_a_copy(pick_place):
  task, physics = pick_place.task, pick_place.physics
  views = physics.views
  observed = task.scene_observations(physics)
  for name, value in (('end_effector_position', views.end_effector_position),
                      ('goal_position', views.goal_position),
                      ('joint_positions', views.joint_positions),
                      ('joint_velocities', views.joint_velocities),
                      ('object_orientation', views.object_quaternion),
                      ('object_position', views.object_position)):
    np.testing.assert_array_equal(observed[name], value, err_msg=name)
    observed[name][...] = 7.0
    assert not np.any(task.scene_observations(physics)[name] == 7.0), name
  assert observed['finger_opening'][0] == pytest.approx(physics.finger_opening())
