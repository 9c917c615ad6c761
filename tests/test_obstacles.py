"""Obstacles judged: refused at load where they overlap the arm, the pedestal, the object, a
goal, the randomised region or the plan's path; during an episode any contact with the
robot or the object is counted and fails it with failure_reason `collision`."""

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import obstacles
from cx4_suite.tasks import pick_place

AGENT = {'controller': 'agent', 'action': 'ee_delta'}


def _load(task_name, obstacle, **kwargs):
  return suite.load('cx4', task_name, task_kwargs={'scene': [obstacle], **kwargs})


@pytest.mark.parametrize('obstacle, message', [
    # The 4 x 4 x 16 cm box on the straight line from the cube to the goal.
    (composers.add_obstacle('wall', half_size=(0.02, 0.02, 0.08), pos=(0.18, 0.15, 0.08)),
     r"obstacle 'wall' stands in the way of (APPROACH|MOVE)"),
    # A box the cube starts inside.
    (composers.add_obstacle('blk', half_size=(0.02,) * 3, pos=(0.18, 0.30, 0.02)),
     r"obstacle 'blk' overlaps object_geom by 15\.0 mm where the task starts"),
    (composers.add_obstacle('post', half_size=(0.01, 0.01, 0.06), pos=(0.05, 0.15, 0.06)),
     r"obstacle 'post' overlaps (flange|palm)_geom .* where the task starts"),
    (composers.add_obstacle('collar', half_size=(0.1, 0.1, 0.02), pos=(0.48, 0.15, 0.2)),
     r"obstacle 'collar' overlaps pedestal"),
    (composers.add_obstacle('lid', half_size=(0.03, 0.03, 0.004), pos=(0.18, 0.0, 0.004)),
     r"obstacle 'lid' covers where 'target_object' must rest once placed"),
])
@pytest.mark.parametrize('controller', ['scripted', 'agent'])
def test_an_obstacle_in_the_way_is_refused_at_load_naming_it(obstacle, message, controller):
  with pytest.raises(errors.InvalidParameterError, match=message) as refused:
    _load('pick_place', obstacle, controller=controller)
  assert refused.value.parameter == 'scene'


def test_an_obstacle_in_the_randomised_region_is_refused_naming_it():
  pebble = composers.add_obstacle('pebble', half_size=(0.005,) * 3, pos=(0.242, -0.085, 0.005))
  with pytest.raises(errors.InvalidParameterError,
                     match="obstacle 'pebble' stands in the region randomised scenes draw"):
    _load('pick_place', pebble, randomize=True)
  _load('pick_place', pebble)  # the fixed scene's path passes clear of it


def test_an_obstacle_clear_of_the_plan_is_accepted_and_never_touched():
  post = composers.add_obstacle('post', half_size=(0.01, 0.01, 0.06), pos=(0.30, 0.45, 0.06))
  result = evaluation.run_episode(_load('pick_place', post))
  assert result.success and result.metrics['obstacle_contacts'] == 0
  assert result.metrics['failure_reason'] == ''


def test_a_collision_is_counted_and_fails_the_episode_naming_the_obstacle():
  """A post clear of the plan: an agent that drives the gripper into it touches it, and
  the episode cannot succeed."""
  post = composers.add_obstacle('post', half_size=(0.01, 0.01, 0.05), pos=(0.26, 0.42, 0.05))
  env = _load('pick_place', post, **AGENT, time_limit=2.0)

  def into_the_post(time_step):
    action = np.zeros(5)
    tool = time_step.observation['end_effector_position']
    action[:3] = np.clip((np.array([0.26, 0.42, 0.06]) - tool) / 0.005, -1.0, 1.0)
    action[4] = 1.0
    return action

  result = evaluation.run_episode(env, into_the_post)
  assert result.metrics['obstacle_contacts'] > 0
  assert not result.success
  reason = result.metrics['failure_reason']
  # The collision came first: the time limit that ended the episode after it is not its reason.
  assert reason.startswith("collision: palm_geom touched obstacle 'post'"), reason
  assert env.task.reward_terms(env.physics).collided
  env.reset()  # the next episode starts with a clean record
  assert env.task.episode_metrics(env.physics)['obstacle_contacts'] == 0
  assert not env.task.reward_terms(env.physics).collided


def test_a_scene_without_obstacles_lists_none_and_counts_none():
  env = suite.load('cx4', 'pick_place', task_kwargs=AGENT)
  env.reset()
  assert env.physics.obstacle_geom_ids == () and env.physics.obstacle_contacts() == []
  assert obstacles.boxes(env.physics) == []
  assert env.task.episode_metrics(env.physics)['obstacle_contacts'] == 0


def test_the_physics_lists_every_added_obstacle_by_name():
  scene = [composers.add_obstacle(name, half_size=(0.01,) * 3, pos=(x, 0.45, 0.01))
           for name, x in (('a', 0.25), ('b', 0.30))]
  env = suite.load('cx4', 'pick_place', task_kwargs={'scene': scene})
  assert [name for name, _, _ in obstacles.boxes(env.physics)] == ['a', 'b']


def test_an_obstacle_on_a_later_leg_of_a_plan_is_refused_naming_that_leg():
  plan = plans.pick_and_place() + plans.retreat(0.08) + plans.pick('red') + plans.place('red',
                                                                                       'bin')
  scene = [composers.add_object('red', 0.0075, (0.2466, -0.0903)),
           composers.add_goal('bin', (0.2466, 0.3903, 0.0))]
  pick_place.plan_task(plan, scene)  # clear without the post, which the first leg passes
  post = composers.add_obstacle('post', (0.01, 0.01, 0.12), (0.29, 0.15, 0.12))
  with pytest.raises(errors.InvalidParameterError,
                     match=r"'post' stands in the way of MOVE \(place\(object='red', goal='bin'\)\)"):
    pick_place.plan_task(plan, scene + [post])
