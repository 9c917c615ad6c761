"""The scripted pick-and-place on our model: the chapter's 21.5, and its agent variant."""

import numpy as np
import pytest

import cx4_suite
from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import suite

NO_ACTION = np.zeros(0)


@pytest.fixture(scope='module')
def scripted_episode(default_pick_place):
  """The default scripted episode (conftest's, shared), with the state, weld flag and object
  position after every control step."""
  return default_pick_place.env, default_pick_place.result.steps, default_pick_place.trace


def test_scripted_episode_succeeds_like_the_chapter(scripted_episode):
  env, steps, _ = scripted_episode
  metrics = env.task.episode_metrics(env.physics)
  assert metrics['success']
  assert metrics['final_distance'] < 0.03
  assert metrics['states'].split(',') == list(fsm.STATES)
  assert metrics['ik_failures'] == 0
  assert 700 <= steps - 150 <= 800  # the chapter's episode takes about 750 control steps


def test_weld_is_on_exactly_from_the_end_of_grasp_to_the_start_of_release(scripted_episode):
  """States are recorded after each step: the step that ends GRASP switches the weld on
  and enters DWELL_C; the step that enters RELEASE still holds it, the next lets go."""
  _, _, trace = scripted_episode
  welded_states = [state for state, welded, _ in trace if welded]
  assert welded_states[0] == 'DWELL_C' and welded_states[-1] == 'RELEASE'
  assert set(welded_states) == {'DWELL_C', 'LIFT', 'DWELL_D', 'MOVE', 'DWELL_E', 'PLACE',
                                'DWELL_F', 'RELEASE'}
  assert welded_states.count('RELEASE') == 1
  first = next(i for i, (state, _, _) in enumerate(trace) if state == 'DWELL_C')
  last = max(i for i, (_, welded, _) in enumerate(trace) if welded)
  assert all(welded for _, welded, _ in trace[first:last + 1])


def test_object_follows_the_lift_and_lands_on_the_goal(scripted_episode):
  env, _, trace = scripted_episode
  lift = [position[2] for state, _, position in trace if state == 'LIFT']
  assert lift[-1] - lift[0] > 0.1  # lift height 0.12 m
  assert np.all(np.diff(lift) > -1e-4)
  final = trace[-1][2]
  np.testing.assert_allclose(final[:2], env.physics.goal_position()[:2], atol=0.003)
  assert final[2] == pytest.approx(env.physics.object_half_size(), abs=1e-3)


def test_weld_relpose_is_computed_so_the_object_does_not_jump():
  env = suite.load('cx4', 'pick_place')
  env.reset()
  while env.task.state != 'DWELL_C':
    before = env.physics.object_position()
    env.step(NO_ACTION)
  after = env.physics.object_position()
  assert np.linalg.norm(after - before) < 5e-4
  relpose = env.physics.model.eq_data[0, 3:6]
  # The gripper's position in the object's frame, measured now, is what the weld holds.
  physics = env.physics
  rotation = physics.data.xmat[physics.object_ids().body].reshape(3, 3)
  measured = rotation.T @ (physics.data.xpos[physics.gripper_body_id]
                           - physics.data.xpos[physics.object_ids().body])
  np.testing.assert_allclose(relpose, measured, atol=5e-4)


def test_reset_mid_grasp_restores_weld_and_replays_the_fresh_episode():
  used = suite.load('cx4', 'pick_place', task_kwargs={'random': 5})
  used.reset()
  pristine = used.physics.model.eq_data[0].copy()
  while used.task.state != 'LIFT':
    used.step(NO_ACTION)
  assert used.physics.weld_active()
  assert not np.array_equal(used.physics.model.eq_data[0], pristine)
  fresh = suite.load('cx4', 'pick_place', task_kwargs={'random': 5})
  first_used, first_fresh = used.reset(), fresh.reset()
  assert not used.physics.weld_active()
  np.testing.assert_array_equal(used.physics.model.eq_data[0], pristine)
  for name in first_used.observation:
    np.testing.assert_array_equal(first_used.observation[name], first_fresh.observation[name])
  for _ in range(400):
    a, b = used.step(NO_ACTION), fresh.step(NO_ACTION)
    assert a.reward == b.reward
    for name in a.observation:
      np.testing.assert_array_equal(a.observation[name], b.observation[name])


@pytest.mark.parametrize('kwargs, message', [
    ({'v_max': 0}, r'v_max .*\[0.01, 2\].*0'),
    ({'v_max': 1e-6}, r'v_max .*\[0.01, 2\].*1e-06'),
    ({'a_max': -1}, 'a_max'),
    ({'dwell': -0.5}, r'dwell .*\[0, 10\]'),
    ({'grip_time': float('nan')}, 'grip_time'),
    ({'kp': 0}, 'kp'),
    ({'finger_travel': 0.05}, r'^finger_travel .*\(0, 0.03\]'),
    ({'object_half': 0.0}, r'^object_half must be a finite number in \[0.005, 0.05\], got 0.0'),
    ({'object_half': 1e-4}, r'^object_half must be .*got 0.0001'),
    ({'object_xy': (0.1, float('inf'))}, '^object_xy must be 2 finite real numbers'),
    ({'object_xy': (True, False)}, '^object_xy must be 2 finite real numbers'),
    ({'goal': ['0.18', '0', '0']}, '^goal must be 3 finite real numbers'),
    ({'controller': 'human'}, r"controller must be one of 'scripted', 'agent', got 'human'"),
    ({'lift_height': 0.0}, 'lift_height'),
    ({'random': 'seven'}, r"random must be None, an integer seed .* got 'seven'"),
    ({'random': -1}, 'random must be None'),
    ({'goal': (0.18, float('nan'), 0.0)}, '^goal must be 3 finite real numbers'),
    ({'randomize': 'yes'}, r'randomize must be True or False'),
    ({'randomize': 1.0}, r'randomize must be True or False, got 1.0'),
])
def test_out_of_range_kwargs_raise_naming_the_value(kwargs, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    suite.load('cx4', 'pick_place', task_kwargs=kwargs)


def test_unreachable_goal_is_reported_before_the_episode():
  with pytest.raises(errors.UnreachableTargetError,
                     match=r'^goal: the MOVE waypoint .* cannot be reached .* the arm reaches'
                           r' 0.3-0.37 m from the base axis'):
    suite.load('cx4', 'pick_place', task_kwargs={'goal': (-0.6, 0.15, 0.0)})


def test_unreachable_object_is_reported_before_the_episode():
  with pytest.raises(errors.UnreachableTargetError,
                     match=r'^object_xy: the APPROACH waypoint .* 0.720 m from the base axis'):
    suite.load('cx4', 'pick_place', task_kwargs={'object_xy': (1.2, 0.15)})


def test_agent_action_spec_and_bad_actions():
  env = suite.load('cx4', 'pick_place', task_kwargs={'controller': 'agent'})
  spec = env.action_spec()
  assert spec.shape == (7,)
  np.testing.assert_array_equal(spec.minimum, -1.0)
  np.testing.assert_array_equal(spec.maximum, 1.0)
  env.reset()
  good = np.zeros(7)
  env.step(good)
  env.step(np.ones(7, dtype=np.float32))  # at the bounds, in float32
  with pytest.raises(errors.InvalidActionError, match=r'shape \(7,\), got shape \(6,\)'):
    env.step(good[:6])
  with pytest.raises(errors.InvalidActionError, match='finite'):
    env.step(np.where(np.arange(7) == 2, np.nan, good))
  with pytest.raises(errors.InvalidActionError, match=r'action\[6\] = 1.02 is outside .*-1, 1'):
    env.step(np.append(good[:6], 1.02))
  with pytest.raises(errors.InvalidActionError, match='dtype <U3'):
    env.step(np.array(['0.1'] * 7))
  with pytest.raises(errors.InvalidActionError, match='dtype complex128'):
    env.step(np.zeros(7) + 5j)


def test_scripted_task_refuses_any_action_but_an_empty_one():
  env = suite.load('cx4', 'pick_place')
  env.reset()
  env.step(np.zeros(0, dtype=np.float32))
  with pytest.raises(errors.InvalidActionError):
    env.step('garbage')
  with pytest.raises(errors.InvalidActionError, match=r'shape \(0,\), got shape \(7,\)'):
    env.step(np.zeros(7))


@pytest.mark.slow
@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_the_packaged_expert_drives_the_agent_task(action):
  env = suite.load('cx4', 'pick_place', task_kwargs={'controller': 'agent', 'action': action})
  expert = cx4_suite.expert_policy(env)
  welded = []
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(expert(time_step))
    welded.append(env.physics.weld_active())
  assert expert.phase in ('open', 'retreat')  # it succeeds once the fingers have opened
  assert any(welded) and not welded[-1]
  assert time_step.discount == 0.0  # ended on success, not truncated
  metrics = env.task.episode_metrics(env.physics)
  assert metrics['success'], metrics
