"""What the pick-and-place tasks share, at its edges: where each object rests once placed on
a stand-in that answers by name, the task's defaults, each placement's facts read for its own
object, the scene restored and drawn per episode by name (goals, welds, towers, a support)."""

import types

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import fsm
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import common
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import pick_place


class _Named:
  """Answers the sites and half-sizes `resting_place` reads, by name (None: the scene's)."""

  GOALS = {None: 0, 'bin': 1}  # site ids
  OBJECTS = {None: 2, 'base': 3, 'red': 4}
  HALVES = {None: 0.0075, 'base': 0.02, 'red': 0.01}

  def goal_id(self, name=None):
    return self.GOALS[name]

  def object_ids(self, name=None):
    return types.SimpleNamespace(site=self.OBJECTS[name])

  def object_half_size(self, name=None):
    return self.HALVES[name]


SITE_POSITIONS = np.array([(9.0, 9.0, 0.0), (1.0, 2.0, 0.0), (8.0, 8.0, 0.0075),
                           (3.0, 4.0, 0.02), (5.0, 6.0, 0.01)])


def test_an_object_rests_on_its_named_goal_its_own_half_size_up():
  place = manipulation.resting_place(_Named(), ('red', 'bin', None))
  assert place == (4, 1, (0.01,))
  assert manipulation.rest_position(SITE_POSITIONS, place) == [1.0, 2.0, 0.01]


def test_an_object_rests_on_the_named_object_below_both_half_sizes_up():
  place = manipulation.resting_place(_Named(), ('red', None, 'base'))
  assert place == (4, 3, (0.02, 0.01))
  assert manipulation.rest_position(SITE_POSITIONS, place) == [3.0, 4.0, 0.02 + 0.02 + 0.01]


class _Task(manipulation.PickPlaceTask):
  """The shared task, with the observation and reward a task adds."""

  def get_observation(self, physics):
    return {}

  def get_reward(self, physics):
    return 0.0


def test_a_task_of_no_plan_is_the_chapters_fixed_placement_and_uses_its_seed():
  task = _Task(fsm.PickPlaceParams(), manipulation.TOLERANCE, random=3)
  assert task.randomize is False and task.plan == plans.pick_and_place()
  assert not task.several_placements
  assert task.random.randint(1 << 30) == np.random.RandomState(3).randint(1 << 30)
  plan = plans.pick_and_place() + plans.retreat() + plans.pick('red') + plans.place('red', 'bin')
  assert _Task(fsm.PickPlaceParams(), manipulation.TOLERANCE, plan=plan).several_placements


@pytest.fixture(name='sort')
def sort_env():
  """The agents' sort of two friction cubes (4.6 cm: the closed fingers touch them)."""
  env = suite.load('cx4', 'sort', task_kwargs={'random': 0, 'controller': 'agent',
                                               'grasp': 'friction'})
  env.reset()
  return env


def test_a_placements_facts_are_of_its_own_object(sort):
  task, physics = sort.task, sort.physics
  physics.set_object_pose(physics.end_effector_position(), 0.0, 'cube_2')
  common.start_arm(physics, physics.home_arm_pose(), 0.0)  # the pads closed on cube_2
  physics.activate_weld('cube_2')
  physics.forward()
  second, first = task.facts(physics, 1), task.facts(physics, 0)
  assert second.name == 'cube_2' and second.welded and not first.welded
  assert second.contacts == (True, True) and first.contacts == (False, False)
  assert second.between is True and first.between is False
  assert second.tool == physics.end_effector_position().tolist() == first.tool


def test_a_placements_facts_from_values_read_for_it_are_its_own_objects(sort):
  task, physics = sort.task, sort.physics
  physics.set_object_pose(physics.end_effector_position(), 0.0, 'cube_2')
  common.start_arm(physics, physics.home_arm_pose(), 0.0)  # the pads closed on cube_2
  physics.forward()
  values = physics.buffer.take(physics.grasp_indices('cube_2')).tolist()
  assert task.facts(physics, 1, values) == task.facts(physics, 1)
  assert task.facts(physics, 1).contacts == (True, True)  # cube_2's own, not the scene's cube


def test_each_episode_puts_every_goal_and_weld_back_by_name():
  env = suite.load('cx4', 'sort', task_kwargs={'random': 0, 'controller': 'agent'})
  physics = env.physics
  welds = physics.model.eq_data.copy()  # as compiled, before any episode
  env.reset()
  goal = physics.goal_position('goal_2')
  physics.set_goal_position(goal + [0.05, 0.02, 0.0], 'goal_2')
  physics.model.eq_data[:] += 0.01
  env.reset()
  np.testing.assert_array_equal(physics.goal_position('goal_2'), goal)
  assert np.isfinite(welds).all() and welds.any()
  np.testing.assert_array_equal(physics.model.eq_data, welds)
  assert not np.array_equal(physics.goal_position(), goal)


def test_a_placement_found_moved_keeps_the_time_it_was_first_found():
  env = suite.load('cx4', 'sort', task_kwargs={'random': 0, 'controller': 'agent'})
  env.reset()
  task, physics = env.task, env.physics
  first, second = task.placements
  for index, placement in enumerate((first, second)):
    physics.set_object_pose(task.facts(physics, index).desired, 0.0, placement[0])
  physics.forward()
  assert task.current_facts(physics)[0] == 1
  physics.set_object_pose(np.add(task.facts(physics, 0).desired, [0.1, 0.0, 0.0]), 0.0,
                          first[0])
  physics.forward()
  physics.data.time = 0.5
  assert task.current_facts(physics)[0] == 0
  physics.data.time = 1.5
  assert task.current_facts(physics)[0] == 0
  assert task.failure_reason(physics).endswith(
      "; it had rested there, and was found moved at 0.50 s, while 'cube_2' was placed")


def _tower_task(seed):
  """A randomised task whose cube 'upper' starts on the cube 'lower' and is carried to 'bin'."""
  scene = [composers.add_object('lower', 0.0125, (0.2, 0.35)),
           composers.add_object('upper', 0.0075, on='lower',
                                **pick_place.grasps.object_contacts('weld')),
           composers.add_goal('bin', (0.2466, -0.0903, 0.0))]
  plan = (plans.pick_and_place() + plans.retreat(0.08) + plans.pick('upper')
          + plans.place('upper', 'bin'))
  return pick_place.plan_task(plan, scene, controller='agent', randomize=True, random=seed,
                              separation=0.1)


def test_a_randomised_tower_moves_as_one_and_each_goal_is_drawn_by_name():
  starts, goals = [], []
  for seed in range(3):
    env = _tower_task(seed)
    env.reset()
    physics = env.physics
    top, bottom = physics.object_position('upper'), physics.object_position('lower')
    np.testing.assert_allclose(top[:2], bottom[:2], atol=1e-9)
    assert top[2] == pytest.approx(2 * 0.0125 + 0.0075)
    default, goal = physics.object_position(), physics.goal_position()
    assert np.linalg.norm(default[:2] - goal[:2]) >= 0.1 - 1e-9  # the object is not the goal's
    starts.append(tuple(bottom[:2]))
    goals.append(tuple(physics.goal_position('bin')[:2]))
  assert len(set(starts)) == 3 and len(set(goals)) == 3
  assert (0.2466, -0.0903) not in goals and (0.2, 0.35) not in starts


def test_a_randomised_goals_support_stands_square_under_it():
  env = suite.load('cx4', 'stack', task_kwargs={'random': 1, 'controller': 'agent',
                                                'randomize': True})
  env.reset()
  np.testing.assert_allclose(env.physics.object_quaternion(env.task.support), [1, 0, 0, 0],
                             atol=1e-12)


def test_placements_are_watched_each_time_the_state_changes_and_only_then(monkeypatch):
  env = suite.load('cx4', 'sort', task_kwargs={'random': 0, 'controller': 'agent'})
  env.reset()
  task, physics = env.task, env.physics
  states = {}  # the state the task is in, set by hand
  monkeypatch.setattr(type(task), 'state', property(lambda self: states.get(self)))
  first, second = task.placements
  for index, placement in enumerate((first, second)):
    physics.set_object_pose(task.facts(physics, index).desired, 0.0, placement[0])
  physics.forward()
  states[task] = 'PLACE'
  task.watch_placements(physics)  # a new state: it looks, and finds both placed
  physics.set_object_pose(np.add(task.facts(physics, 0).desired, [0.1, 0.0, 0.0]), 0.0,
                          first[0])
  physics.forward()
  physics.data.time = 0.5
  task.watch_placements(physics)  # the same state: it does not look
  physics.data.time = 1.0
  states[task] = 'RELEASE'
  task.watch_placements(physics)  # a new state: it looks, and finds the first moved
  physics.data.time = 2.0
  assert task.failure_reason(physics).endswith(
      "; it had rested there, and was found moved at 1.00 s, while 'cube_2' was placed")


def test_where_each_object_rests_is_known_before_the_first_episode():
  env = suite.load('cx4', 'stack', task_kwargs={'random': 0, 'cubes': 3})  # set up, never reset
  task, physics = env.task, env.physics
  bottom, top = task.placements
  physics.forward()
  np.testing.assert_allclose(task.facts(physics, 0).desired, physics.goal_position(bottom[1])
                             + [0, 0, physics.object_half_size(bottom[0])], atol=1e-12)
  np.testing.assert_allclose(task.facts(physics, 1).desired, physics.object_position(top[2])
                             + [0, 0, physics.object_half_size(top[2])
                                + physics.object_half_size(top[0])], atol=1e-12)
