"""The agent tasks: action modes, staged and sparse rewards, success and termination, the
packaged experts, and dm_env's conformance checks on every task and mode."""

import unittest

import numpy as np
import pytest
from dm_env import test_utils

import cx4_suite
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import ik
from cx4_suite import suite
from cx4_suite.tasks import actions
from cx4_suite.tasks import reach
from cx4_suite.tasks import rewards

AGENT_VARIANTS = [
    ('pick_place', {'controller': 'agent'}),
    ('pick_place', {'controller': 'agent', 'action': 'ee_delta', 'reward': 'sparse'}),
    ('pick_place_friction', {'controller': 'agent', 'action': 'ee_delta'}),
    ('stack', {'controller': 'agent', 'randomize': True}),
    ('reach', {}),
    ('reach', {'action': 'ee_delta', 'reward': 'sparse'}),
    ('hold', {}),
    ('hold', {'action': 'ee_delta'}),
]
SHORT = 1.0  # s
# The expert's stages, by its phases.
STAGES = {'reach': ('approach', 'descend'), 'grasp': ('close',), 'lift': ('lift',),
          'carry': ('carry',), 'place': ('lower', 'open', 'retreat')}


def _load(task_name, kwargs, **more):
  return suite.load('cx4', task_name, task_kwargs={**kwargs, **more})


def _conformance_case(task_name, kwargs):
  """Returns dm_env's own checks of one variant: specs, first, mid and last steps, with
  uniform random actions within the spec until past the time limit."""

  class Case(test_utils.EnvironmentTestMixin, unittest.TestCase):

    def make_object_under_test(self):
      return _load(task_name, kwargs, time_limit=SHORT, random=0)

    def make_action_sequence(self):
      random = np.random.RandomState(0)
      spec = self.environment.action_spec()
      for _ in range(int(SHORT / 0.02) + 10):
        yield random.uniform(spec.minimum, spec.maximum)

  Case.__name__ = Case.__qualname__ = (
      f'TestConformance_{task_name}_' + '_'.join(f'{k}_{v}' for k, v in kwargs.items()))
  return Case


for _variant in AGENT_VARIANTS:
  _case = _conformance_case(*_variant)
  globals()[_case.__name__] = _case
del _variant, _case


def test_both_action_modes_take_values_in_minus_one_to_one():
  for mode, size in (('joint', 7), ('ee_delta', 5)):
    env = _load('pick_place', {'controller': 'agent', 'action': mode})
    spec = env.action_spec()
    assert spec.shape == (size,) and spec.dtype == np.float64
    np.testing.assert_array_equal(spec.minimum, -1.0)
    np.testing.assert_array_equal(spec.maximum, 1.0)
    env.reset()
    for bound in (-1.0, 1.0):
      env.step(np.full(size, bound, dtype=np.float32))
      env.step(np.full(size, bound, dtype=np.float64))
    with pytest.raises(errors.InvalidActionError, match=r'outside its range \[-1, 1\]'):
      env.step(np.full(size, 1.0 + 1e-6))


def test_joint_actions_map_onto_the_control_ranges():
  env = _load('hold', {})
  env.reset()
  env.step(np.array([-1.0, 1.0, 0.0, 0.5, -0.5, 1.0, 1.0]))
  ranges = env.physics.model.actuator_ctrlrange
  targets = env.physics.data.ctrl
  np.testing.assert_allclose(targets[0], ranges[0, 0])
  np.testing.assert_allclose(targets[1], ranges[1, 1])
  np.testing.assert_allclose(targets[2], ranges[2].mean())
  np.testing.assert_allclose(targets[3], ranges[3, 0] + 0.75 * np.ptp(ranges[3]))
  np.testing.assert_allclose(targets[6:8], ranges[6, 1])  # the fingers fully open


def test_a_cartesian_step_moves_the_tool_that_far_with_the_tool_down():
  env = _load('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  start = env.physics.end_effector_position()
  action = np.array([0.25, -0.125, 0.0, 0.0, -1.0])  # 0.25 m/s: the tool keeps within MAX_LEAD
  for _ in range(20):
    env.step(action)
  for _ in range(25):
    env.step(np.array([0.0, 0.0, 0.0, 0.0, -1.0]))  # hold still and settle
  moved = env.physics.end_effector_position() - start
  # Twenty steps of a[:3] * MAX_STEP move the reference 0.1 m and -0.05 m; the tool follows.
  np.testing.assert_allclose(moved, [20 * 0.25 * actions.MAX_STEP, -20 * 0.125 * actions.MAX_STEP,
                                     0.0], atol=2e-3)
  np.testing.assert_allclose(env.physics.tool_axis(), [0, 0, -1], atol=0.01)


def test_a_yaw_action_turns_the_fingers_about_the_vertical():
  env = _load('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  before = env.physics.finger_axis()
  for _ in range(5):
    env.step(np.array([0.0, 0.0, 0.0, 1.0, -1.0]))
  for _ in range(25):
    env.step(np.array([0.0, 0.0, 0.0, 0.0, -1.0]))
  after = env.physics.finger_axis()
  turned = np.arctan2(np.cross(before, after)[2], np.dot(before, after))
  assert turned == pytest.approx(5 * actions.MAX_YAW, abs=0.01)


def test_the_reference_does_not_wind_up_past_its_lead():
  env = _load('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  for _ in range(30):
    tool = env.physics.end_effector_position()  # where the reference is held against
    env.step(np.array([0.0, 0.0, -1.0, 0.0, -1.0]))  # down, into the floor and beyond
  task_actions = env.task.actions
  assert np.linalg.norm(task_actions.reference - tool) <= actions.MAX_LEAD + 1e-12
  # Thirty full steps would have put it 0.6 m down; the arm barely moves against the floor.
  lead = np.linalg.norm(task_actions.reference - env.physics.end_effector_position())
  assert lead == pytest.approx(actions.MAX_LEAD, abs=1e-3)
  for _ in range(round(2 * actions.MAX_LEAD / actions.MAX_STEP)):  # as far up as it led down
    env.step(np.array([0.0, 0.0, 1.0, 0.0, -1.0]))
  assert task_actions.reference[2] > env.physics.end_effector_position()[2]  # up at once


def _pushed_into_the_floor(steps=30):
  """The tool point (m) after `steps` full steps down from reach's start, ee_delta mode."""
  env = _load('reach', {'action': 'ee_delta', 'terminate_on_success': False}, random=0)
  env.reset()
  for _ in range(steps):
    env.step(np.array([0.0, 0.0, -1.0, 0.0, -1.0]))
  return env.physics.end_effector_position()


def test_a_converged_solve_towards_an_unreachable_reference_stops_once_it_stalls(monkeypatch):
  """ee_delta's solve to convergence every step (IK_METHOD 'converged', what it did before
  the differential IK, which the benchmark compares)."""
  monkeypatch.setattr(actions, 'IK_METHOD', 'converged')
  iterations = []
  solve = ik.DlsIkSolver.solve

  def counting(self, *args, **kwargs):
    result = solve(self, *args, **kwargs)
    iterations.append((result.iterations, result.converged))
    return result

  monkeypatch.setattr(ik.DlsIkSolver, 'solve', counting)
  stalled = _pushed_into_the_floor()
  assert not any(converged for _, converged in iterations[-10:])  # the floor is out of reach
  assert max(count for count, _ in iterations[-10:]) <= 5
  # Full solves (300 iterations each) take the arm to nearly the same place, pressed on the
  # floor (3.4 mm apart after 30 steps).
  monkeypatch.setattr(actions, 'IK_STALL_RATIO', None)
  iterations.clear()
  full = _pushed_into_the_floor()
  assert [count for count, _ in iterations[-10:]] == [ik.MAX_ITERATIONS] * 10
  np.testing.assert_allclose(stalled, full, atol=4e-3)
  # The differential IK, one step a control step, presses the tool to nearly the same place.
  monkeypatch.setattr(actions, 'IK_METHOD', 'differential')
  np.testing.assert_allclose(_pushed_into_the_floor(), full, atol=4e-3)


def test_agent_observations_are_documented_sorted_and_have_no_state():
  env = _load('pick_place', {'controller': 'agent', 'action': 'ee_delta'})
  observation = env.reset().observation
  assert list(observation) == sorted(observation)
  assert 'state' not in observation and 'finger_contacts' not in observation  # weld grasp
  np.testing.assert_allclose(observation['gripper_to_object'],
                             env.physics.object_position() - env.physics.end_effector_position())
  np.testing.assert_array_equal(observation['weld_active'], [0.0])
  np.testing.assert_array_equal(observation['reference_position'],
                                env.physics.end_effector_position())
  np.testing.assert_array_equal(observation['goal_xy'], env.physics.goal_position()[:2])
  friction = _load('pick_place_friction', {'controller': 'agent'}).reset().observation
  assert 'weld_active' not in friction and 'reference_position' not in friction
  np.testing.assert_array_equal(friction['finger_contacts'], [0.0, 0.0])


@pytest.mark.parametrize('task_name, kwargs', [
    ('pick_place', {'controller': 'agent', 'action': 'ee_delta'}),
    ('pick_place_friction', {'controller': 'agent'}),
    ('stack', {'controller': 'agent', 'action': 'ee_delta'}),
    ('reach', {'action': 'ee_delta'}),
])
def test_no_observation_entry_is_constant_over_randomised_scenes(task_name, kwargs):
  """Every entry of every observation varies over a few randomised episodes, the expert's
  and random actions': nothing the task keeps constant is handed to a learner."""
  if 'controller' in kwargs:
    kwargs = {**kwargs, 'randomize': True}
  seen = []
  for seed in range(3):  # the expert's episode (grasps, weld), then random actions
    env = _load(task_name, kwargs, random=seed, time_limit=12.0 if seed == 0 else 0.4)
    random = np.random.RandomState(seed)
    spec = env.action_spec()
    policy = cx4_suite.expert_policy(env) if seed == 0 else (
        lambda _: random.uniform(spec.minimum, spec.maximum))
    time_step = env.reset()
    while not time_step.last():
      seen.append(np.concatenate([np.ravel(v) for v in time_step.observation.values()]))
      time_step = env.step(policy(time_step))
  names = [f'{key}[{i}]' for key, value in time_step.observation.items()
           for i in range(np.size(value))]
  constant = [name for name, column in zip(names, np.array(seen).T) if np.ptp(column) == 0.0]
  assert not constant


@pytest.fixture(scope='module')
def expert_episode():
  """An expert's agent pick_place (dense reward) with the machine's state at every step."""
  env = _load('pick_place', {'controller': 'agent'})
  expert = cx4_suite.expert_policy(env)
  trace = []
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(expert(time_step))
    trace.append((expert.phase, time_step.reward, time_step.discount))
  return env, trace


def test_the_dense_reward_rises_over_every_stage_of_the_experts_episode(expert_episode):
  _, trace = expert_episode
  previous_end = 0.0
  for stage, states in STAGES.items():  # each stage ends higher than it began and than the last
    values = [reward for state, reward, _ in trace[:-1] if state in states]
    assert values, stage
    assert values[-1] >= values[0] and values[-1] > previous_end, (stage, values, previous_end)
    previous_end = values[-1]
  assert all(0.0 <= reward < 1.0 for _, reward, _ in trace[:-1])
  steps_left = round(12.0 / 0.02) - len(trace)  # the agent's time limit, less the steps taken
  assert trace[-1][1] == 1.0 + steps_left  # success pays the rest of the horizon at once


def test_the_grasp_lifts_the_reward_above_every_unheld_value(expert_episode):
  _, trace = expert_episode
  before = max(reward for state, reward, _ in trace if state in STAGES['reach'])
  after = min(reward for state, reward, _ in trace if state in STAGES['lift'])
  assert before <= rewards.HOLD_BASE <= after


def test_an_expert_episode_ends_on_success_with_discount_zero(expert_episode):
  env, trace = expert_episode
  assert trace[-1][2] == 0.0 and all(discount == 1.0 for *_, discount in trace[:-1])
  assert env.task.success(env.physics)
  assert len(trace) < 12.0 / 0.02  # before the time limit


def test_without_terminate_on_success_the_episode_runs_to_its_time_limit():
  env = _load('reach', {'terminate_on_success': False}, time_limit=4.0)
  result = evaluation.run_episode(env, 'expert')
  assert result.steps == 200 and result.success


def test_the_sparse_reward_is_the_success_flag():
  env = _load('reach', {'reward': 'sparse'})
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(expert(time_step))
    assert time_step.reward == float(env.task.success(env.physics))
  assert time_step.reward == 1.0


def test_success_needs_the_object_released_and_at_rest():
  env = _load('pick_place', {'controller': 'agent'})
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  placed_but_held = False
  while not time_step.last():
    time_step = env.step(expert(time_step))
    if env.task.placed(env.physics) and env.physics.weld_active():
      placed_but_held = True
      assert not env.task.success(env.physics)
  assert placed_but_held


@pytest.mark.slow
def test_a_uniform_random_policy_neither_succeeds_nor_earns_a_quarter_of_the_expert():
  expert, = evaluation.evaluate('pick_place', {'controller': 'agent'}, policy='expert')
  random = np.random.RandomState(0)
  results = evaluation.evaluate('pick_place', {'controller': 'agent'}, episodes=3,
                                policy=lambda time_step: random.uniform(-1, 1, 7))
  assert not any(result.success for result in results)
  assert np.mean([result.episode_return for result in results]) < 0.25 * expert.episode_return


@pytest.mark.slow
@pytest.mark.parametrize('task_name, kwargs', [
    ('pick_place', {}), ('pick_place', {'action': 'ee_delta'}),
    ('pick_place_friction', {}), ('pick_place_friction', {'action': 'ee_delta'}),
    ('stack', {}), ('stack', {'action': 'ee_delta', 'grasp': 'friction'}),
])
def test_the_packaged_expert_succeeds_on_randomised_scenes(task_name, kwargs):
  results = evaluation.evaluate(task_name, {'controller': 'agent', 'randomize': True, **kwargs},
                                episodes=3, seed=40, policy='expert')
  assert all(result.success for result in results), [r.metrics for r in results]


def test_the_expert_follows_a_reset_environment():
  env = _load('reach', {})
  expert = cx4_suite.expert_policy(env)
  first = evaluation.run_episode(env, expert)
  first_target = env.task.target.copy()
  second = evaluation.run_episode(env, expert)
  # A new target, and the expert went there, not back to the first.
  assert np.linalg.norm(env.task.target - first_target) > 2 * reach.SUCCESS_DISTANCE
  assert first.success and second.success
  assert env.task.distance(env.physics) < reach.SUCCESS_DISTANCE


def test_tasks_without_an_expert_say_which_have_one():
  env = _load('hold', {})
  with pytest.raises(errors.UnknownNameError, match='reach, have one'):
    cx4_suite.expert_policy(env)
  with pytest.raises(errors.UnknownNameError, match='has no expert policy'):
    cx4_suite.expert_policy(suite.load('cx4', 'pick_place'))


def test_a_masked_action_is_refused_not_read_past_its_mask():
  env = _load('pick_place', {'controller': 'agent'})
  env.reset()
  masked = np.ma.array([5.0, 0, 0, 0, 0, 0, 0], mask=[1, 0, 0, 0, 0, 0, 0])
  with pytest.raises(errors.InvalidActionError, match='masked array'):
    env.step(masked)
