"""The agents' observations laid out in one array a step (`tasks.observations`)."""

import copy

import mujoco
import numpy as np
import pytest

from cx4_suite import suite
from cx4_suite.tasks import observations


def _stepped(task='pick_place', steps=40, **kwargs):
  env = suite.load('cx4', task, task_kwargs={'controller': 'agent', 'random': 1, **kwargs})
  env.reset()
  random = np.random.RandomState(0)
  spec = env.action_spec()
  for _ in range(steps):
    env.step(random.uniform(spec.minimum, spec.maximum))
  return env


def _plain(env):
  """The observations as the physics' accessors compute them, one array each."""
  physics, task = env.physics, env.task
  views = physics.views
  obs = {'end_effector_position': physics.end_effector_position(),
         'end_effector_velocity': physics.end_effector_velocity(),
         'finger_axis': physics.finger_axis()[:2],
         'finger_opening': np.array([physics.finger_opening()]),
         'goal_xy': physics.goal_position()[:2],
         'gripper_to_object': views.object_position - views.end_effector_position,
         'joint_positions': physics.joint_positions(),
         'joint_velocities': physics.joint_velocities(),
         'object_orientation': physics.object_quaternion(),
         'object_position': physics.object_position(),
         'object_to_goal': views.goal_position - views.object_position}
  if task.params.grasp == 'weld':
    obs['weld_active'] = np.array([float(physics.weld_active())])
  else:
    obs['finger_contacts'] = np.array(physics.finger_contacts(), dtype=float)
  obs.update(task.actions.observations())
  return obs


@pytest.mark.parametrize('task, action', [('pick_place', 'joint'), ('pick_place', 'ee_delta'),
                                          ('pick_place_friction', 'joint')])
def test_the_observations_equal_the_accessors_bit_for_bit(task, action):
  env = _stepped(task, action=action)
  observation = env.task.get_observation(env.physics)
  plain = _plain(env)
  assert list(observation) == sorted(plain)
  for name, value in plain.items():
    assert observation[name].dtype == np.float64 and observation[name].shape == value.shape
    np.testing.assert_array_equal(observation[name], value, err_msg=name)


def _plain_of_turn(env, index):
  """The observations of a sequence's placement `index`, computed accessor by accessor."""
  physics, task = env.physics, env.task
  obj, goal_name, on = task.placements[index]
  position = physics.object_position(obj)
  if on is None:
    goal = physics.goal_position(goal_name)
  else:
    goal = physics.object_position(on) + [0.0, 0.0, physics.object_half_size(on)]
  plain = _plain(env)
  plain.update(goal_xy=goal[:2], gripper_to_object=position - physics.end_effector_position(),
               object_orientation=physics.object_quaternion(obj), object_position=position,
               object_to_goal=goal - position,
               objects_placed=np.array([float(index > i) for i in range(len(task.placements))]))
  if task.params.grasp == 'weld':
    plain['weld_active'] = np.array([float(physics.weld_active(obj))])
  else:
    plain['finger_contacts'] = np.array(physics.finger_contacts(obj), dtype=float)
  return plain


@pytest.mark.parametrize('task, kwargs', [('sort', {}), ('stack', {'cubes': 3}),
                                          ('sort', {'grasp': 'friction', 'action': 'ee_delta'})])
def test_a_sequence_observes_the_object_whose_turn_it_is_and_its_target(task, kwargs):
  env = suite.load('cx4', task, task_kwargs={'controller': 'agent', 'random': 2, **kwargs})
  time_step, policy, turns = env.reset(), None, set()
  from cx4_suite import episodes  # pylint: disable=import-outside-toplevel
  policy = episodes.expert_policy(env)
  while not time_step.last():
    index = int(sum(time_step.observation['objects_placed']))
    turns.add(index)
    plain = _plain_of_turn(env, index)
    assert list(time_step.observation) == sorted(plain)
    for name, value in plain.items():
      np.testing.assert_allclose(time_step.observation[name], value, rtol=0, atol=1e-15,
                                 err_msg=name)
    time_step = env.step(policy(time_step))
  assert turns == set(range(len(env.task.placements)))  # every object had its turn


def test_the_spec_is_the_observations_names_shapes_and_dtypes_in_alphabetical_order():
  env = _stepped(steps=0)
  spec = env.observation_spec()
  sizes = {'end_effector_position': 3, 'end_effector_velocity': 3, 'finger_axis': 2,
           'finger_opening': 1, 'goal_xy': 2, 'gripper_to_object': 3, 'joint_positions': 8,
           'joint_velocities': 8, 'object_orientation': 4, 'object_position': 3,
           'object_to_goal': 3, 'weld_active': 1}
  assert list(spec) == sorted(sizes)
  assert {name: s.shape for name, s in spec.items()} == {n: (k,) for n, k in sizes.items()}
  assert all(s.dtype == np.float64 for s in spec.values())


def test_every_step_gives_new_arrays_that_later_steps_leave_alone():
  env = _stepped(steps=5)
  first = env.step(np.zeros(7)).observation
  kept = {name: value.copy() for name, value in first.items()}
  again = env.task.get_observation(env.physics)
  for _ in range(5):
    env.step(np.ones(7) * 0.5)
  again['joint_positions'][:] = 7.0  # an agent's own writes reach no other observation
  for name, value in kept.items():
    np.testing.assert_array_equal(first[name], value, err_msg=name)
  assert not np.shares_memory(first['joint_positions'], again['joint_positions'])


def test_an_observation_after_the_steps_own_reads_the_physics_as_it_is_now():
  env = _stepped(steps=5)
  physics = env.physics
  env.task.get_observation(physics)  # the step's own, as env.step takes it
  physics.set_object_pose([0.3, 0.1, 0.2], 0.0)
  physics.forward()
  again = env.task.get_observation(physics)
  np.testing.assert_array_equal(again['object_position'], [0.3, 0.1, 0.2])
  np.testing.assert_array_equal(again['gripper_to_object'],
                                np.subtract([0.3, 0.1, 0.2], physics.end_effector_position()))


def test_a_copied_environment_observes_its_own_physics():
  env = _stepped(steps=5)
  observed = env.task.get_observation(env.physics)
  twin = copy.deepcopy(env)
  for name, value in twin.task.get_observation(twin.physics).items():  # before it steps
    np.testing.assert_array_equal(value, observed[name], err_msg=name)
  twin.step(np.ones(7))
  np.testing.assert_array_equal(twin.task.get_observation(twin.physics)['joint_positions'],
                                twin.physics.joint_positions())
  assert not np.array_equal(env.task.get_observation(env.physics)['joint_positions'],
                            twin.physics.joint_positions())


def test_a_layout_puts_read_then_computed_entries_and_names_them_in_order():
  layout = observations.Layout(read=(('b', [2, 0]), (None, [1]), ('a', [3])),
                               computed=(('c', 2),))
  values = layout.read(np.array([10.0, 11.0, 12.0, 13.0]))
  observation = layout.observation(values, [5.0, 6.0])
  assert list(observation) == ['a', 'b', 'c']
  assert [observation[name].tolist() for name in 'abc'] == [[13.0], [12.0, 10.0], [5.0, 6.0]]


@pytest.mark.parametrize('read, computed, message', [
    ((('a', [0]),), (('a', 1),), 'named once'),
    ((('a', [0]),), (('b', 0),), 'has a size'),
])
def test_a_layout_refuses_a_name_twice_or_an_empty_entry(read, computed, message):
  with pytest.raises(ValueError, match=message):
    observations.Layout(read, computed)


def test_the_velocity_is_mujocos_of_the_tool_site():
  env = _stepped(steps=30)
  physics = env.physics
  velocity = np.zeros(6)
  mujoco.mj_objectVelocity(physics.model.ptr, physics.data.ptr, mujoco.mjtObj.mjOBJ_SITE,
                           physics.end_effector_id, velocity, 0)
  observed = env.task.get_observation(physics)['end_effector_velocity']
  assert np.linalg.norm(velocity[3:]) > 1e-3  # moving: the test could tell a wrong value
  np.testing.assert_array_equal(observed, velocity[3:])


def test_a_read_of_an_object_opens_with_that_objects_grasp_entries():
  env = _stepped('sort', steps=3)
  physics, observer = env.physics, env.task._observer  # pylint: disable=protected-access
  for name in env.task.plan.objects():
    _, floats = observer.read(name)
    grasp = physics.buffer.take(physics.grasp_indices(name)).tolist()
    assert floats[:len(grasp)] == grasp
    assert physics.grasp_state_of(floats, name) == physics.grasp_state(name)
