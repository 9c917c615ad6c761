"""The agent pick-and-place's own rules, one at a time: the reward's terms, the weld that
switches on as the fingers close around an object and off as they open, the friction
grasp's hold, the reading a step keeps, copies, and a sequence's reward."""

import copy
import pickle

import numpy as np
import pytest

import cx4_suite
from cx4_suite import composers
from cx4_suite import failures
from cx4_suite import suite
from cx4_suite.tasks import agent_place
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

STILL = np.array([0.0] * 6 + [1.0])  # joint mode: the arm at mid-range, the fingers open


def _load(task='pick_place', **kwargs):
  return suite.load('cx4', task, task_kwargs={'controller': 'agent', **kwargs})


def _stepped(env, steps=15, seed=0):
  """Resets `env` and steps it by `steps` uniform random actions."""
  random = np.random.RandomState(seed)
  env.reset()
  for _ in range(steps):
    env.step(random.uniform(-1.0, 1.0, env.action_spec().shape))
  return env


def test_the_reach_term_is_the_tool_points_distance_from_the_grasp_point():
  env = _stepped(_load())
  physics, task = env.physics, env.task
  tool, centre = physics.end_effector_position(), physics.object_position()
  grasp_point = centre + [0.0, 0.0, task.params.grasp_height]
  assert np.all(np.abs(tool - grasp_point) > 1e-3)  # off along every axis
  terms = task.reward_terms(physics)
  assert terms.reach_distance == pytest.approx(np.linalg.norm(tool - grasp_point), abs=1e-12)
  assert terms.collided is False and terms.held is False


def test_the_closure_term_counts_only_with_the_object_between_the_pads():
  env = _load()
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  travel = env.task.actions.travel
  seen = set()
  while not time_step.last():
    time_step = env.step(expert(time_step))
    between = env.task.facts(env.physics).between
    closure = max(0.0, 1.0 - env.physics.finger_opening() / travel) if between else 0.0
    assert env.task.reward_terms(env.physics).closure == closure
    seen.add((between, 0.0 < closure < 1.0))
  assert {(True, True), (False, False)} <= seen  # partly closed around it, and away from it


def _between_the_pads(env, name=None):
  """Puts object `name` where the open pads straddle it (its centre midway between them)."""
  physics = env.physics
  pads = physics.finger_geom_ids
  centre = physics.data.geom_xpos[list(pads)].mean(axis=0)
  axis = physics.finger_axis()
  physics.set_object_pose(centre, float(np.arctan2(axis[1], axis[0])), name)
  physics.forward()
  assert physics.object_between_fingers(name)


def _fingers_at(env, opening):
  env.physics.data.qpos[6:8] = opening
  env.physics.forward()
  assert env.physics.finger_opening() == opening


def _welds_on_closing(before, after, name=None, other=None):
  """Whether a step whose fingers close from opening `before` to `after` (each a fraction of
  the travel) around object `name`, object `other` welded already (None: none), leaves
  `name` welded; the sort scene where either is given."""
  env = _load('pick_place' if name is None and other is None else 'sort')
  env.reset()
  task, physics = env.task, env.physics
  if other is not None:
    physics.activate_weld(other)
  _between_the_pads(env, name)
  task._opening = before * task.actions.travel
  _fingers_at(env, after * task.actions.travel)
  task.after_step(physics)
  return physics.weld_active(name)


CLOSED = agent_place.AGENT_CLOSED_FRACTION


def test_the_weld_switches_on_as_the_fingers_close_past_the_fraction_from_at_or_above_it():
  assert _welds_on_closing(CLOSED, 0.5 * CLOSED)
  assert _welds_on_closing(1.0, 0.5 * CLOSED)
  assert not _welds_on_closing(1.0, CLOSED)  # onto the fraction only: not past it
  assert not _welds_on_closing(0.9 * CLOSED, 0.5 * CLOSED)  # closed already: no grasp


def test_a_sequence_welds_the_object_between_the_fingers_by_its_name_and_one_at_a_time():
  assert _welds_on_closing(1.0, 0.5 * CLOSED, name='cube_2')
  assert not _welds_on_closing(1.0, 0.5 * CLOSED, name='target_object', other='cube_2')


def test_the_weld_releases_once_the_commanded_opening_passes_half_the_travel():
  env = _load()
  env.reset()
  env.physics.activate_weld()
  grip_at_half = STILL.copy()
  grip_at_half[6] = 0.0  # (0 + 1) / 2 of the travel: AGENT_OPEN_FRACTION exactly
  env.task.before_step(grip_at_half, env.physics)
  assert env.physics.weld_active()
  grip_at_half[6] = 1e-6
  env.task.before_step(grip_at_half, env.physics)
  assert not env.physics.weld_active()


def test_a_sequence_releases_the_welded_object_by_its_name():
  env = _load('sort')
  env.reset()
  env.physics.activate_weld('cube_2')
  env.task.before_step(STILL, env.physics)  # the fingers open
  assert not env.physics.weld_active('cube_2')


@pytest.mark.parametrize('contacts, between, held', [
    ((True, True), True, True), ((True, False), True, False), ((False, True), True, False),
    ((True, True), False, False)])
def test_a_friction_grasp_holds_with_both_pads_on_the_object_between_them(contacts, between,
                                                                         held):
  task = _load('pick_place_friction').task
  facts = manipulation.StepFacts([0.0] * 3, [0.0] * 3, [0.0] * 3, contacts, False, 0.0, between)
  assert task._held(facts) is held


def test_a_step_read_before_the_physics_moved_is_read_again():
  env = _stepped(_load(), steps=3)
  physics, task = env.physics, env.task
  moved = physics.object_position() + [0.05, -0.04, 0.0]
  physics.set_object_pose(moved, 0.0)
  physics.step()  # outside the environment: the time moves on
  measures = task.success_measures(physics)
  d_xy, dz = rewards.offsets(physics.object_position().tolist(),
                             task.desired_position(physics).tolist())
  assert measures == {'goal_distance_xy': d_xy, 'goal_height_error': dz}


def test_the_task_reads_the_physics_it_is_handed():
  env = _stepped(_load(), steps=3)
  twin = env.physics.copy(share_model=True)
  twin.set_object_pose(twin.object_position() + [0.03, 0.0, 0.0], 0.0)
  twin.forward()
  observation = env.task.get_observation(twin)  # the step's own was taken: read anew, of twin
  np.testing.assert_array_equal(observation['object_position'], twin.object_position())
  assert not np.array_equal(observation['object_position'], env.physics.object_position())


def test_a_copy_reads_its_own_physics_and_a_new_task_pickles():
  pickle.dumps(_load().task)  # before any step: nothing of a reading to leave out
  env = _stepped(_load(), steps=5)
  twin = copy.deepcopy(env)
  for _ in range(5):
    time_step = twin.step(STILL)
  np.testing.assert_array_equal(time_step.observation['joint_positions'],
                                twin.physics.data.qpos[:8])
  assert not np.array_equal(time_step.observation['joint_positions'],
                            env.physics.data.qpos[:8])


def test_the_tasks_defaults_and_kwargs_reach_it():
  default = agent_place.AgentPickPlace(_load().task.params, manipulation.TOLERANCE)
  assert (default.action, default.reward, default.terminate_on_success,
          default.randomize) == ('joint', 'dense', True, False)
  assert _load(reward='sparse').task.reward == 'sparse'
  # sort draws its cubes and goals 0.1 m apart, farther than a one-cube scene's default.
  assert _load('sort', randomize=True).task.separation == 0.1 != scenes.MIN_SEPARATION


def test_a_seed_draws_the_same_randomised_scene():
  starts = [_load(randomize=True, random=seed).reset().observation['object_position']
            for seed in (3, 3, 4)]
  np.testing.assert_array_equal(starts[0], starts[1])
  assert not np.array_equal(starts[0], starts[2])


def test_an_episode_that_ran_out_of_time_says_so_and_one_that_succeeded_says_nothing():
  env = _load(terminate_on_success=False)
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(expert(time_step))
  assert env.task.failure_reason(env.physics) == ''  # it rests on its goal at the time limit
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(STILL)
  reason = env.task.failure_reason(env.physics)
  assert reason.startswith(f'{failures.TIMEOUT}: the time limit ended the episode at ')
  assert reason.endswith(manipulation.PickPlaceTask.failure_reason(env.task, env.physics))


def test_a_sequences_reward_is_the_placed_count_and_the_current_objects_reward_over_n():
  env = _stepped(_load('sort'), steps=3)
  task, physics = env.task, env.physics
  facts = task.facts(physics, 0)
  one = rewards.dense(facts.object, facts.desired, task._terms(facts, physics.finger_opening()),
                      task.tolerance)
  assert task.get_reward(physics) == pytest.approx((0 + one) / 2 - 1.0, abs=1e-12)
  for obj, _, _ in task.placements:  # every cube set down on its goal, at rest
    index = [placed for placed, _, _ in task.placements].index(obj)
    physics.set_object_pose(manipulation.rest_position(physics.views.site_positions,
                                                       task.resting[index]), 0.0, obj)
  physics.data.qvel[:] = 0.0
  physics.data.qpos[6:8] = task.actions.travel
  physics.forward()
  task.after_step(physics)
  assert task.get_reward(physics) == 0.0  # success, with termination: 1 less
  assert task.get_termination(physics) == 0.0


def test_a_stacks_randomised_goal_carries_its_support_cube_along():
  env = _load('stack', randomize=True, random=2)
  env.reset()
  task, physics = env.task, env.physics
  np.testing.assert_allclose(physics.object_position(task.support)[:2],
                             physics.goal_position()[:2], rtol=0, atol=1e-12)


def test_the_reward_colours_follow_an_agents_reward():
  env = suite.load('cx4', 'pick_place',
                   task_kwargs={'controller': 'agent', 'terminate_on_success': False},
                   visualize_reward=True)
  env.reset()
  rgba = env.physics.model.mat_rgba.copy()
  env.physics.activate_weld()  # held: the reward rises past its hold stage
  closed = STILL.copy()
  closed[6] = -1.0
  time_step = env.step(closed)
  assert time_step.reward >= rewards.HOLD_BASE
  assert not np.array_equal(env.physics.model.mat_rgba, rgba)


def test_a_sequence_of_cubes_of_two_sizes_observes_the_current_ones_goal_and_sizes():
  env = _load('sort', scene=[composers.resize_object(0.02, object='cube_2')])
  env.reset()
  task, physics = env.task, env.physics
  assert task.object_half_sizes(physics) == [physics.object_half_size(), 0.02]
  first_place = manipulation.rest_position(physics.views.site_positions, task.resting[0])
  physics.set_object_pose(first_place, 0.0)  # the first cube rests on its goal
  physics.forward()
  observation = env.task.get_observation(physics)
  np.testing.assert_array_equal(observation['objects_placed'], [1.0, 0.0])
  goal = physics.goal_position('goal_2')
  np.testing.assert_allclose(observation['goal_xy'], goal[:2], rtol=0, atol=1e-15)
  np.testing.assert_allclose(observation['object_to_goal'],
                             goal - physics.object_position('cube_2'), rtol=0, atol=1e-15)
