"""The numbers the README states as rules, each asserted here as that number, and where a
task answers for it without an episode, the rule on both sides of its threshold.

(The reward formulas' weights, scales and tolerances are pinned in test_rewards_units.py,
the grasp's waits and limits in test_grasp_units.py, the model's facts in test_model.py.)
"""

import math

import numpy as np
import pytest

from cx4_suite import gym
from cx4_suite import model
from cx4_suite import suite
from cx4_suite.tasks import actions
from cx4_suite.tasks import agent_place
from cx4_suite.tasks import common
from cx4_suite.tasks import experts
from cx4_suite.tasks import hold
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import obstacles
from cx4_suite.tasks import reach
from cx4_suite.tasks import rewards
from cx4_suite.tasks import several_cubes
from cx4_suite.tasks import time_limits

CONTROL_STEP = 0.02  # s, one action every 10 steps of 2 ms (the chapter's)


def test_the_control_step():
  assert common.CONTROL_TIMESTEP == CONTROL_STEP


# Agents: the ee_delta action

def test_the_ee_delta_step_turn_and_leads():
  """README: the reference moved by a[0:3] times 0.005 m (at most 0.25 m/s), the fingers'
  axis turned by a[3] * 0.03 rad, the reference within 5 cm of the tool and the finger
  reference within 0.3 rad of the fingers' axis."""
  assert actions.MAX_STEP == 0.005  # m a control step
  assert actions.MAX_STEP / CONTROL_STEP == pytest.approx(0.25)  # m/s
  assert actions.MAX_YAW == 0.03  # rad a control step
  assert actions.MAX_LEAD == 0.05  # m
  assert actions.MAX_YAW_LEAD == 0.3  # rad
  assert actions.MODES == ('joint', 'ee_delta')


# Agents: success where the object rests

def test_pick_and_place_succeeds_within_three_centimetres_across_and_five_millimetres_up():
  assert manipulation.TOLERANCE == rewards.Tolerance(xy=0.03, z=0.005)  # m


@pytest.mark.parametrize('offset, succeeds', [
    ((0.0299, 0.0, 0.0), True), ((0.0301, 0.0, 0.0), False),
    ((0.0, 0.0, 0.0049), True), ((0.0, 0.0, 0.0051), False),
    ((0.0, 0.0, -0.0049), True), ((0.0, 0.0, -0.0051), False),
])
def test_an_agents_pick_and_place_pays_success_just_inside_the_tolerance(offset, succeeds):
  env = suite.load('cx4', 'pick_place', task_kwargs={'controller': 'agent', 'random': 0})
  desired = np.array([0.3, 0.1, 0.0075])
  info = rewards.RewardTerms(reach_distance=0.1, closure=0.0, held=False, released=True,
                             object_speed=0.0)._asdict()
  paid = env.task.compute_reward(desired + offset, desired, info)
  assert (paid == 0.0) is succeeds  # with termination, success pays 0 and nothing else does


def test_the_weld_closes_at_a_fifth_of_the_travel_and_a_command_above_half_releases():
  """README: the weld switches on when the fingers' opening passes 20% of the travel with the
  object between the pads."""
  assert agent_place.AGENT_CLOSED_FRACTION == 0.2
  assert agent_place.AGENT_OPEN_FRACTION == 0.5


# Agents: levels

def test_reach_and_reach_easy():
  """README: reach has a 1 cm tolerance, the 5 mm step and shapes over 0.5 m; reach_easy a 5
  cm tolerance, targets within 15 cm, shaping over 0.2 m, 2 cm steps and 2 s episodes."""
  assert reach.TOLERANCE == 0.01  # m
  assert rewards.TARGET_RANGE == 0.5  # m
  assert reach.EASY == {'tolerance': 0.05, 'target_distance': 0.15, 'shaping_range': 0.2,
                        'action': 'ee_delta', 'action_scale': 0.02, 'time_limit': 2.0}
  assert round(reach.EASY['time_limit'] / CONTROL_STEP) == 100  # steps
  easy = suite.load('cx4', 'reach_easy', task_kwargs={'random': 0})
  assert (easy.task.tolerance, easy.task.target_distance, easy.task.shaping_range) == (
      0.05, 0.15, 0.2)
  assert easy.task.action_scale == 0.02


@pytest.mark.parametrize('task, tolerance', [('reach', 0.01), ('reach_easy', 0.05)])
def test_reach_succeeds_just_inside_its_tolerance_and_not_just_outside(task, tolerance):
  env = suite.load('cx4', task, task_kwargs={'random': 0})
  target = np.array([-0.3, 0.0, 0.1])
  inside = target + [0.99 * tolerance, 0.0, 0.0]
  outside = target + [0.0, 1.01 * tolerance, 0.0]
  assert env.task.compute_reward(inside, target, {}) == 0.0
  assert env.task.compute_reward(outside, target, {}) < 0.0
  np.testing.assert_array_equal(
      env.task.compute_reward(np.array([inside, outside]), np.array([target, target]), {}) == 0,
      [True, False])


# Agents: horizons

def test_the_episodes_lengths():
  """README: reach 6 s (300 steps), the agent pick-and-place tasks 12 s (600 steps) an object
  placed, scripted ones 30 s, and 40 s an object in plans of several."""
  assert reach.TIME_LIMIT == 6.0 and round(reach.TIME_LIMIT / CONTROL_STEP) == 300
  assert time_limits.AGENT_TIME_LIMIT == 12.0
  assert round(time_limits.AGENT_TIME_LIMIT / CONTROL_STEP) == 600
  assert time_limits.TIME_LIMIT == 30.0
  assert time_limits.SEQUENCE_TIME_LIMIT == 40.0
  assert hold.TIME_LIMIT == 5.0
  assert common.MAX_TIME_LIMIT == 600.0


def test_the_scenes_of_several_cubes_retreat_eight_centimetres_and_keep_ten_apart():
  """README's own two-bins task writes what sort does: retreat(0.08), separation=0.1, the red
  cube at (0.2466, 0.3903) on the ring 0.335 m about the base."""
  assert several_cubes.RETREAT_HEIGHT == 0.08 and several_cubes.SEPARATION == 0.1
  assert several_cubes.RING_CUBE_XY == (0.2466, 0.3903)
  assert abs(math.dist(model.BASE_XY, several_cubes.RING_CUBE_XY) - 0.335) < 1e-4


@pytest.mark.parametrize('task, kwargs, steps', [
    ('pick_place', {}, 1500),
    ('pick_place', {'controller': 'agent'}, 600),
    ('sort', {}, 4000),
    ('sort', {'controller': 'agent'}, 1200),
    ('reach', {}, 300),
])
def test_each_task_ends_at_its_stated_time_limit(task, kwargs, steps):
  """make_gym_env's spec carries the task's time limit in control steps (README)."""
  env = gym.make_gym_env(task, {'random': 0, **kwargs})
  assert env.spec.max_episode_steps == steps
  env.close()


# Agents: the expert

def test_the_experts_speeds():
  """README: in ee_delta the expert moves its reference at up to 0.15 m/s, slowing at 1 m/s^2;
  in joint mode it leads the tool by what the servos' lag needs for about 0.1 m/s."""
  assert experts.REFERENCE_SPEED == 0.15  # m/s
  assert experts.ACCELERATION == 1.0  # m/s^2
  assert experts.CRUISE_SPEED == 0.1  # m/s


# Composers: obstacles

def test_an_obstacle_keeps_five_millimetres_from_the_swept_gripper_and_object():
  assert obstacles.CLEARANCE == 0.005  # m
