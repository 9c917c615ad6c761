"""The expert's motion maths (property tests) and its observation-only decisions."""

import math
import re

import hypothesis
from hypothesis import strategies as st
import numpy as np
import pytest

import cx4_suite
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.distributions import Uniform
from cx4_suite.tasks import expert_routes
from cx4_suite.tasks import experts
from cx4_suite.tasks import pick_place

POINTS = st.tuples(*[st.floats(-0.5, 0.5)] * 3)
SPEEDS = st.tuples(*[st.floats(-0.3, 0.3)] * 3)
AXES = st.floats(-math.pi, math.pi).map(lambda angle: (math.cos(angle), math.sin(angle)))
PROPERTY = hypothesis.settings(max_examples=300, deadline=None, derandomize=True)


@PROPERTY
@hypothesis.given(POINTS, POINTS)
def test_a_reference_step_moves_straight_at_most_a_cruise_step_and_lands(reference, waypoint):
  moved = np.array(experts.reference_step(reference, waypoint))
  reference, waypoint = np.array(reference), np.array(waypoint)
  step, before = np.linalg.norm(moved - reference), np.linalg.norm(waypoint - reference)
  assert step <= experts.REFERENCE_SPEED * 0.02 + 1e-12
  assert np.linalg.norm(waypoint - moved) == pytest.approx(before - step, abs=1e-12)
  if before <= math.sqrt(2 * experts.ACCELERATION * before) * 0.02:
    np.testing.assert_array_equal(moved, waypoint)  # near enough: onto it


@PROPERTY
@hypothesis.given(POINTS, SPEEDS, POINTS, st.floats(0.01, 0.2))
def test_the_lead_target_lies_on_the_way_within_the_lead_the_speed_allows(tool, velocity,
                                                                         waypoint, lag):
  command = np.array(experts.lead_target(tool, velocity, waypoint, lag))
  tool, waypoint = np.array(tool), np.array(waypoint)
  lead = np.linalg.norm(command - tool)
  assert lead <= experts.CRUISE_SPEED * lag + 1e-12 or np.array_equal(command, waypoint)
  # On the segment from the tool to the waypoint.
  assert lead + np.linalg.norm(waypoint - command) == pytest.approx(
      np.linalg.norm(waypoint - tool), abs=1e-9)


@PROPERTY
@hypothesis.given(AXES, st.floats(-math.pi, math.pi))
def test_the_face_normal_is_a_face_of_the_cube_within_45_degrees_of_the_fingers(axis, yaw):
  quaternion = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
  normal = experts.face_normal(axis, quaternion)
  assert math.hypot(*normal) == pytest.approx(1.0)
  assert abs(experts.turn_between(axis, normal)) <= math.pi / 4 + 1e-9
  # Perpendicular or parallel to the cube's x axis: one of its four side faces.
  assert abs(math.sin(2 * (math.atan2(normal[1], normal[0]) - yaw))) < 1e-9


@PROPERTY
@hypothesis.given(AXES, AXES, st.floats(0.0, math.pi))
def test_turning_towards_an_axis_turns_by_at_most_the_limit(axis, target, limit):
  turned = experts.turned_towards(axis, target, limit)
  assert abs(experts.turn_between(axis, turned)) <= limit + 1e-9
  assert abs(experts.turn_between(turned, target)) <= abs(
      experts.turn_between(axis, target)) + 1e-9


@pytest.mark.slow
@pytest.mark.parametrize('task_name, kwargs', [
    ('pick_place', {'controller': 'agent', 'action': 'ee_delta', 'randomize': True}),
    ('pick_place_friction', {'controller': 'agent', 'randomize': True}),
    ('reach', {'action': 'ee_delta'}),
])
def test_the_expert_decides_from_the_observation_alone(task_name, kwargs):
  """Two experts, one that has followed the episode and a fresh one, give the same action
  for the same observation at every step: no timer, no memory."""
  env = suite.load('cx4', task_name, task_kwargs={**kwargs, 'random': 3})
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  phases = set()
  while not time_step.last():
    observation = env.task.get_observation(env.physics)
    action = expert(time_step)
    fresh = env.task.expert_policy(env.physics).act(observation)
    np.testing.assert_array_equal(action, fresh)
    phases.add(expert.phase)
    time_step = env.step(action)
  assert env.task.success(env.physics)
  assert phases <= set(expert.phases) and len(phases) >= (1 if task_name == 'reach' else 7)


ROUTE = expert_routes.Route(points=((plans.LIFT, (0.18, 0.0, 0.1425)),
                                    (plans.MOVE_TO, (0.18, 0.2, 0.16)),
                                    (plans.MOVE_TO, (0.18, 0.3, 0.16))), before=(0.18, 0.0, 0.0225))


@pytest.mark.parametrize('tool, target', [
    ((0.18, 0.0, 0.03), (plans.LIFT, [0.18, 0.0, 0.1425])),  # straight up first
    ((0.18, 0.0, 0.1326), (plans.MOVE_TO, [0.18, 0.2, 0.16])),  # 1 cm short of the lift: risen
    ((0.18, 0.17, 0.15), (plans.MOVE_TO, [0.18, 0.2, 0.16])),  # short of the first via's plane
    ((0.18, 0.191, 0.15), (plans.MOVE_TO, [0.18, 0.3, 0.16])),  # within 1 cm of it: passed
    ((0.18, 0.29, 0.16), (plans.MOVE_TO, [0.18, 0.3, 0.16])),
    ((0.18, 0.3, 0.13), None),  # lowering below the last via: passed, the expert's own phases
])
def test_the_route_heads_for_the_point_after_the_last_one_passed(tool, target):
  assert expert_routes.route_target(ROUTE, list(tool)) == target


@pytest.mark.parametrize('plan, refused', [
    (plans.pick() + plans.place() + plans.wait(1.0), 'plan step 2 (wait(seconds=1.0))'),
    (plans.pick() + plans.place() + plans.move_to((0.18, 0.1, 0.1)), 'plan step 2 (move_to('),
    (plans.move_to((0.15, 0.1, 0.1)) + plans.pick() + plans.move_to((0.18, 0.1, 0.1))
     + plans.place() + plans.retreat(), None),
])
def test_the_agents_refuse_a_plan_their_expert_cannot_follow_naming_the_step(plan, refused):
  if refused is None:
    expert_routes.check_followable(plan)
    return
  with pytest.raises(errors.InvalidParameterError, match=re.escape(refused)):
    pick_place.plan_task(plan, controller='agent')


# A wall between the start and the goal, too tall to carry the cube over at the carry height:
# refused at load for pick() + place(), and routed over it with two move_to positions. Each
# episode draws the cube's start within 1 cm and its mass.
WALL = [composers.place_object((Uniform(0.17, 0.19), Uniform(-0.01, 0.01))),
        composers.place_goal((0.18, 0.30, 0.0)), composers.set_object_mass(Uniform(0.005, 0.1)),
        composers.add_obstacle('wall', (0.02, 0.01, 0.055), (0.18, 0.20, 0.055))]
OVER_THE_WALL = (plans.pick() + plans.move_to((0.18, 0.20, 0.16))
                 + plans.move_to((0.18, 0.30, 0.16)) + plans.place())


def test_the_wall_is_in_the_way_of_the_direct_plan_and_the_scripted_route_clears_it():
  with pytest.raises(errors.InvalidParameterError, match="obstacle 'wall' stands in the way of"
                                                         r' MOVE \(place\(\)\)'):
    pick_place.plan_task(plans.pick() + plans.place(), WALL)
  result = evaluation.run_episode(pick_place.plan_task(OVER_THE_WALL, WALL, random=0))
  assert result.success and result.metrics['obstacle_contacts'] == 0


@pytest.mark.slow
@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_the_expert_follows_the_route_over_the_wall_on_50_seeds(action):
  """The README's >= 95%: 50 episodes, each drawing its start and mass."""
  env = pick_place.plan_task(OVER_THE_WALL, WALL, controller='agent', action=action, random=0)
  results = [evaluation.run_episode(env, cx4_suite.expert_policy(env)) for _ in range(50)]
  succeeded = sum(result.success for result in results)
  assert succeeded >= 48, [r.metrics['failure_reason'] for r in results if not r.success]
  assert sum(result.metrics['obstacle_contacts'] for result in results) == 0
  assert len({result.metrics['set_object_mass.mass'] for result in results}) == 50
