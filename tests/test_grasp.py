"""The grasp strategies in episodes: a real friction grasp (no weld) and how it fails, and a
turned cube squeezed on two faces."""

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import fsm
from cx4_suite import suite

NO_ACTION = np.zeros(0)


def _run(env, on_step=None):
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(NO_ACTION)
    if on_step:
      on_step(env)
  return env.task.episode_metrics(env.physics)


@pytest.fixture(scope='module')
def friction_episode():
  env = suite.load('cx4', 'pick_place_friction')
  trace = []
  metrics = _run(env, lambda e: trace.append(dict(
      state=e.task.state, welded=bool(e.physics.data.eq_active[0]),
      tool=e.physics.end_effector_position(), object=e.physics.object_position(),
      contacts=e.physics.finger_contacts())))
  return env, metrics, trace


def test_friction_episode_succeeds_with_the_weld_never_active(friction_episode):
  _, metrics, trace = friction_episode
  assert metrics['success'], metrics
  assert metrics['states'].split(',') == list(fsm.STATES)
  assert not any(step['welded'] for step in trace)


def test_object_height_follows_the_gripper_during_lift(friction_episode):
  _, _, trace = friction_episode
  lift = [step for step in trace if step['state'] == 'LIFT']
  tool_rise = lift[-1]['tool'][2] - lift[0]['tool'][2]
  assert tool_rise > 0.1
  for step in lift:
    offset = step['tool'][2] - step['object'][2]
    assert offset == pytest.approx(lift[0]['tool'][2] - lift[0]['object'][2], abs=2e-3)


def test_grasp_ends_only_once_both_pads_touch(friction_episode):
  _, _, trace = friction_episode
  grasp = [step for step in trace if step['state'] == 'GRASP']
  assert len(grasp) >= 30 - 1  # at least grip_time (0.6 s) of closing
  first_carry = next(step for step in trace if step['state'] == 'DWELL_C')
  assert first_carry['contacts'] == (True, True)
  assert not any(step['contacts'][0] for step in trace if step['state'] == 'APPROACH')


@pytest.mark.parametrize('kwargs, message', [
    ({}, r'too narrow.*object 15.0 mm, closed gap 40.0 mm'),
    ({'object_half': 0.02}, r'zero squeeze margin.*object 40.0 mm, closed gap 40.0 mm'),
    ({'object_half': 0.0315}, r'too wide.*object 63.0 mm.*open gap 64.0 mm'),
])
def test_infeasible_friction_grasps_raise_before_the_episode(kwargs, message):
  with pytest.raises(errors.InfeasibleGraspError, match=message):
    suite.load('cx4', 'pick_place', task_kwargs={'grasp': 'friction', **kwargs})


def test_slippery_fingers_fail_with_a_reason_not_done():
  metrics = _run(suite.load('cx4', 'pick_place_friction', task_kwargs={'friction': 0.05}))
  assert metrics['final_state'] == 'FAILED'
  assert not metrics['success']
  # The cube never left the floor: it was not lifted, rather than dropped.
  assert metrics['failure_reason'].startswith('not_lifted: the object rose 0.')
  assert metrics['failure_reason'].endswith('in LIFT before it left the grasp')


def test_weak_fingers_fail_the_grasp_with_a_reason():
  metrics = _run(suite.load('cx4', 'pick_place_friction', task_kwargs={'finger_kp': 5.0}))
  assert metrics['final_state'] == 'FAILED'
  assert metrics['failure_reason'].startswith('grasp_missed: the fingers do not hold the object')


@pytest.mark.slow
def test_turned_cube_is_squeezed_on_two_faces():
  env = suite.load('cx4', 'pick_place_friction', task_kwargs={'randomize': True, 'random': 1})
  env.reset()
  yaw = 2 * np.arctan2(env.physics.object_quaternion()[3], env.physics.object_quaternion()[0])
  assert abs(yaw) > 0.7  # this seed turns the cube by about 45 degrees
  while env.task.state != 'DWELL_C':
    env.step(NO_ACTION)
  faces = env.physics.object_rotation()[:, :2]
  assert np.max(np.abs(faces.T @ env.physics.finger_axis())) > 0.999
  assert env.physics.finger_contacts() == (True, True)


def test_a_cube_too_heavy_to_lift_is_not_lifted_not_dropped():
  result = evaluation.run_episode(suite.load('cx4', 'pick_place_friction', task_kwargs={
      'scene': [composers.set_object_mass(5.0)]}))
  assert not result.success
  assert result.metrics['failure_reason'].startswith('not_lifted: the object rose 0.')
