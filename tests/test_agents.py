"""The agent tasks: staged and sparse rewards, success and termination, observations, the
packaged experts, and dm_env's conformance checks on every task and mode."""

import unittest

import numpy as np
import pytest
from dm_env import test_utils

import cx4_suite
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import suite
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


@pytest.mark.parametrize('task_name', ['pick_place', 'pick_place_friction'])
def test_the_chapter_placements_step_facts_are_the_general_facts(task_name):
  """`after_step`'s facts of the chapter's placement (the object's half-size read as the
  episode starts) equal `facts(physics, 0)` at every step of an expert episode, a
  randomised scene's."""
  env = suite.load('cx4', task_name, task_kwargs={'controller': 'agent', 'randomize': True,
                                                  'random': 2})
  policy = cx4_suite.expert_policy(env)
  time_step = env.reset()
  welded = held = 0
  while not time_step.last():
    time_step = env.step(policy(time_step))
    facts = env.task._current(env.physics).facts  # pylint: disable=protected-access
    assert facts == env.task.facts(env.physics, 0)
    welded += facts.welded
    held += facts.contacts[0] and facts.contacts[1]
  assert welded or held  # the episode grasped: the facts could tell


def test_the_dense_reward_rises_over_every_stage_of_the_experts_episode(expert_episode):
  _, trace = expert_episode
  previous_end = -1.0
  for stage, states in STAGES.items():  # each stage ends higher than it began and than the last
    values = [reward for state, reward, _ in trace[:-1] if state in states]
    assert values, stage
    assert values[-1] >= values[0] and values[-1] > previous_end, (stage, values, previous_end)
    previous_end = values[-1]
  # With termination (the default) every step before success costs: at least 0.1 (the staged
  # reward tops out at 0.9 short of success), and success, which ends the episode, pays 0.
  assert all(-1.0 <= reward <= -0.1 for _, reward, _ in trace[:-1])
  assert trace[-1][1] == 0.0


def test_the_grasp_lifts_the_reward_above_every_unheld_value(expert_episode):
  _, trace = expert_episode
  before = max(reward for state, reward, _ in trace if state in STAGES['reach'])
  after = min(reward for state, reward, _ in trace if state in STAGES['lift'])
  assert before <= rewards.HOLD_BASE - 1.0 <= after  # paid one less: the episode ends on success


def test_an_expert_episode_ends_on_success_with_discount_zero(expert_episode):
  env, trace = expert_episode
  assert trace[-1][2] == 0.0 and all(discount == 1.0 for *_, discount in trace[:-1])
  assert env.task.success(env.physics)
  assert len(trace) < 12.0 / 0.02  # before the time limit


def test_without_terminate_on_success_the_episode_runs_to_its_time_limit():
  env = _load('reach', {'terminate_on_success': False}, time_limit=4.0)
  result = evaluation.run_episode(env, 'expert')
  assert result.steps == 200 and result.success


@pytest.mark.parametrize('terminate', [True, False])
def test_the_sparse_reward_is_the_success_flag_one_less_with_termination(terminate):
  env = _load('reach', {'reward': 'sparse', 'terminate_on_success': terminate})
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(expert(time_step))
    assert time_step.reward == float(env.task.success(env.physics)) - float(terminate)
  assert time_step.reward == 1.0 - float(terminate)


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
def test_a_uniform_random_policy_neither_succeeds_nor_costs_under_four_times_the_expert():
  """Every step before success costs (termination, the default): the expert pays about 128
  over its 223 steps, a random policy nearly 1 a step for all 600."""
  expert, = evaluation.evaluate('pick_place', {'controller': 'agent'}, policy='expert')
  random = np.random.RandomState(0)
  results = evaluation.evaluate('pick_place', {'controller': 'agent'}, episodes=3,
                                policy=lambda time_step: random.uniform(-1, 1, 7))
  assert not any(result.success for result in results)
  assert expert.success and expert.episode_return < 0.0
  assert np.mean([result.episode_return for result in results]) < 4.0 * expert.episode_return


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
  env = _load('reach', {}, random=0)  # seeded: two targets drawn close would prove nothing
  expert = cx4_suite.expert_policy(env)
  first = evaluation.run_episode(env, expert)
  first_target = env.task.target.copy()
  second = evaluation.run_episode(env, expert)
  # A new target, and the expert went there, not back to the first.
  assert np.linalg.norm(env.task.target - first_target) > 2 * reach.TOLERANCE
  assert first.success and second.success
  assert env.task.distance(env.physics) < reach.TOLERANCE


def test_tasks_without_an_expert_say_which_have_one():
  env = _load('hold', {})
  with pytest.raises(errors.UnknownNameError, match='stack and sort, and reach and reach_easy'):
    cx4_suite.expert_policy(env)
  with pytest.raises(errors.UnknownNameError, match='has no expert policy'):
    cx4_suite.expert_policy(suite.load('cx4', 'pick_place'))


@pytest.mark.parametrize('kwargs', [{'action': 'joint'}, {'action': 'ee_delta'},
                                    {'action': 'joint', 'grasp': 'friction'}])
def test_a_kept_time_step_shows_its_own_steps_values_and_the_physics_then(kwargs):
  """A user keeping time steps sees each one's values after later steps; each observation
  is the physics' state of its step (the finger opening kept with the step's facts)."""
  grasp = kwargs.pop('grasp', 'weld')
  env = _load('pick_place' if grasp == 'weld' else 'pick_place_friction',
              {'controller': 'agent', **kwargs})
  policy = cx4_suite.expert_policy(env)
  kept, copies = [], []
  time_step = env.reset()
  while not time_step.last() and len(kept) < 120:
    time_step = env.step(policy(time_step))
    physics = env.physics
    observation = time_step.observation
    assert observation['finger_opening'][0] == physics.finger_opening()
    np.testing.assert_array_equal(observation['joint_positions'], physics.joint_positions())
    kept.append(time_step)
    copies.append({name: value.copy() for name, value in observation.items()})
  assert len(kept) == 120
  for time_step, copy in zip(kept, copies):
    for name, value in copy.items():
      np.testing.assert_array_equal(time_step.observation[name], value, err_msg=name)
  assert len({kept[0].observation['joint_positions'].tobytes(),
              kept[-1].observation['joint_positions'].tobytes()}) == 2
