"""Carry an object to a goal and set it down: what the scripted and the agent tasks share.

`PickPlaceTask` holds the scene (restored every episode, its distributions
drawn anew (`cx4_suite.variation`), its layout drawn at random from `scenes`
when randomised), where each object must come to rest, and the judgement of
success, the same for one placement and several; `scripted_place.ScriptedPickPlace` runs the chapter's
state machine on it, `agent_place.AgentPickPlace` takes an agent's actions,
and `pick_place_env.build` checks a plan and makes the environment of either.

Success: the object has come to rest (slower than `rewards.REST_SPEED`),
released (no weld, no pad touching it), with its centre within the task's
tolerance of where it rests on the goal: horizontally within `tolerance.xy`
and vertically within `tolerance.z` of the goal plus its half-size, so the
judgement holds for every object size the task accepts.
"""

from typing import NamedTuple

import numpy as np

from cx4_suite import failures
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.plans import geometry
from cx4_suite.tasks import base
from cx4_suite.tasks import collisions
from cx4_suite.tasks import common
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

SETTLE_TIME = 3.0  # s after DONE before success is judged (the chapter's 150 steps)
# The chapter's success (pick_place's, pick_place_friction's and plan_task's): the object's
# centre within 0.03 m of the goal horizontally, the chapter's threshold, and within 5 mm of
# its resting height. Every scripted task's reward falls off beyond its 0.03 m.
TOLERANCE = rewards.Tolerance(xy=0.03, z=0.005)
TRACKING_LIMIT = 0.02  # m: a tool point farther than this behind its command has not kept up


class StepFacts(NamedTuple):
  """What the judgement and the rewards of a step read, as plain values."""
  object: list  # m, the object's centre
  desired: list  # m, where it rests once placed
  tool: list  # m, the tool point
  contacts: tuple  # (left, right): whether each finger pad touches the object
  welded: bool  # the grasp weld is on
  speed: float  # m/s, the object's
  between: bool  # the object lies between the finger pads
  name: str = model.OBJECT_BODY  # the object's

  @property
  def released(self):
    """Whether neither the weld nor a finger pad holds the object."""
    return not self.welded and not (self.contacts[0] or self.contacts[1])


class RestingPlace(NamedTuple):
  """Where a placement's object rests once placed, by site: its target site raised by
  `rises` (m), added in order (the support's half-size, then the object's)."""
  object_site: int  # the object's centre
  target_site: int  # its goal's, or the centre of the object it goes on
  rises: tuple


def resting_place(physics, placement):
  """Returns the `RestingPlace` of `placement` (object, goal, object it goes on), whose sites
  and half-sizes stay while the episode lasts."""
  obj, goal, on = placement
  site, half = physics.object_ids(obj).site, physics.object_half_size(obj)
  if on is None:
    return RestingPlace(site, physics.goal_id(goal), (half,))
  return RestingPlace(site, physics.object_ids(on).site, (physics.object_half_size(on), half))


def rest_position(site_positions, place):
  """Returns where the object of `RestingPlace` `place` rests once placed (m, three floats),
  from the sites' world positions `site_positions`."""
  desired = site_positions[place.target_site].tolist()
  for rise in place.rises:
    desired[2] += rise
  return desired


class PickPlaceTask(base.Task):
  """Carry the object to the goal and set it down there."""

  def __init__(self, params, tolerance, randomize=False, support=None, random=None, plan=None,
               separation=scenes.MIN_SEPARATION):
    """Args:
      params: the `fsm.PickPlaceParams` of the machine's motions, whose heights and grasp
        the agents' expert reads too.
      tolerance: the `rewards.Tolerance` of where each object must rest.
      randomize: whether to draw the objects' starts, their yaws and the goals every episode.
      support: None when the goal lies on the floor, else the name of the free body
        (a cube) the object is set on: it moves with a randomised goal.
      random: seed or `numpy.random.RandomState`.
      plan: the `plans.Plan` whose placements success judges, in order (None: the
        chapter's pick and place of the scene's object onto its goal).
      separation: m between every two objects and goals of a randomised scene.
    """
    super().__init__(random=random)
    self.params = params
    self.tolerance = tolerance
    self.randomize = randomize
    self.support = support
    self.plan = plans.pick_and_place() if plan is None else plan
    self.separation = separation
    self._placements = self.plan.placements
    self._picked = self.plan.objects()
    self._ik = None
    self._weld_data = None
    self._goals = None
    self._variation = None
    self._drawn = {}  # the values the episode's variation drew, by label
    self.start_layout = None  # the episode's `geometry.Layout` as it starts
    self.start_tool = None  # m, the tool point as the episode starts
    self.resting = ()  # each placement's `RestingPlace` (this episode's, once one runs)
    self.obstacles = collisions.ObstacleWatch()
    self._furthest = 0  # the furthest placement under way so far
    self._moved = {}  # placement index -> (s, object being placed) when found undone
    self._watched_state = None
    self._index_of = {obj: index for index, (obj, _, _) in enumerate(self._placements)}
    self.several_placements = len(self._placements) > 1

  # It draws its scene's distributions every episode (`common.environment` asks).
  varies_scene = True

  def set_up(self, physics):
    """Builds the arm's IK solver; keeps the model's pristine welds and goals, what of the
    scene varies, and where each placement's object rests (found again every episode)."""
    super().set_up(physics)
    self._ik = ik.arm_solver(physics)
    self._weld_data = physics.model.eq_data.copy()
    self._goals = {name: physics.goal_position(name) for name in physics.goal_names()}
    self._variation = physics.variation
    self.resting = [resting_place(physics, placement) for placement in self._placements]

  @property
  def solver(self):
    """The arm's `ik.DlsIkSolver` (None before `set_up`)."""
    return self._ik

  def initialize_episode(self, physics):
    physics.model.eq_data[:] = self._weld_data
    physics.release_welds()
    for name, position in self._goals.items():
      physics.set_goal_position(position, name)
    if self._variation:
      fixed, self._drawn = self._variation.draw(self.random)
      self._variation.apply(physics, fixed)
      physics.reset()  # the data starts again from the drawn model's start
    if self.randomize:
      self._randomize(physics)
    common.start_arm(physics, physics.home_arm_pose(), self.open_width(physics))
    physics.forward()
    self.start_layout = geometry.layout(physics, self.plan)
    self.resting = [resting_place(physics, placement) for placement in self._placements]
    self.start_tool = physics.end_effector_position()
    self.obstacles.reset()
    self._furthest, self._moved, self._watched_state = 0, {}, None
    self.start_episode(physics)
    super().initialize_episode(physics)

  def watch_obstacles(self, physics):
    """Counts a step in which the robot or the object touches an obstacle, and keeps the
    first such contact (the state named); subclasses call it after every step."""
    self.obstacles.step(physics, self.state)

  def _randomize(self, physics):
    """Draws the start and yaw of every tower of picked objects (the objects on its bottom
    cube go with it) and every goal (a support goes with the default goal), at least
    `separation` apart."""
    starts = physics.object_starts()
    bottoms = []
    for obj in self._picked:
      while obj in starts:
        obj = starts[obj]
      if obj not in bottoms:
        bottoms.append(obj)
    goals = self.plan.goals()
    drawn, ends = scenes.sample_layout(self.random, bottoms, goals, self.separation)
    for obj, (xy, yaw) in drawn.items():
      physics.place_tower(obj, xy, yaw)
    for goal, xy in ends.items():
      physics.set_goal_position([*xy, self._goals[goal][2]], goal)
      if self.support is not None and goal == model.GOAL_SITE:
        physics.place_tower(self.support, xy, 0.0)

  @property
  def placements(self):
    """The (object, goal, object it goes on) of each placement success judges, in order
    (`plans.Plan.placements`: goal None for a placement on an object, `on` None for one on a
    goal)."""
    return self._placements

  def current_facts(self, physics):
    """Returns (index, `StepFacts`) of the first placement whose object does not yet rest
    released on its target (the last once all earlier ones do).

    A placement found undone after a later one was under way is noted, with the time and
    the object then being placed, for the failure reason to say what moved it.
    """
    last = len(self._placements) - 1
    index = last
    for earlier in range(last):
      facts = self.facts(physics, earlier)
      if not self._rests(facts):
        index = earlier
        break
    else:
      facts = self.facts(physics, last)
    for again in [earlier for earlier in self._moved if earlier < index]:
      del self._moved[again]  # it rests on its target again
    if index < self._furthest:
      self._moved.setdefault(index, (physics.time(), self._placements[self._furthest][0]))
    self._furthest = max(self._furthest, index)
    return index, facts

  def watch_placements(self, physics):
    """Looks for a placement undone (`current_facts`) when the task's state has changed since
    the last look; a task of several placements that does not find its current one every
    step calls it after every step."""
    if self.state != self._watched_state:
      self._watched_state = self.state
      self.current_facts(physics)

  def placements_done(self, physics):
    """Returns one flag a placement, in order: whether its object rests released on its
    target."""
    return [self._rests(self.facts(physics, index)) for index in range(len(self._placements))]

  def start_episode(self, physics):
    """Subclasses start their episode here, the scene in place."""

  def open_width(self, physics):
    """Returns the finger opening (m) the gripper approaches with: the fingers' full travel."""
    return float(physics.finger_joint_range[0][1])

  def desired_position(self, physics):
    """Returns where the object's centre rests once placed (m): the goal plus its half-size up
    (of the current placement)."""
    return np.array(self.facts(physics).desired)

  def facts(self, physics, index=None, values=None):
    """Returns the `StepFacts` of placement `index` (None: the current one) now, as plain
    values; of its object's `values` (`physics.grasp_state_of`'s) where given."""
    if index is None:
      return self.current_facts(physics)[1]
    obj = self._placements[index][0]
    if values is None:
      state = physics.grasp_state(obj)
    else:
      state = physics.grasp_state_of(values, obj)
    desired = rest_position(physics.views.site_positions, self.resting[index])
    return StepFacts(state.position, desired, state.tool, state.contacts,
                     physics.weld_active(obj), state.speed, state.between, obj)

  def placed(self, physics):
    """Whether the object's centre lies within the tolerance of where it rests once placed."""
    facts = self.facts(physics)
    return rewards.placed(facts.object, facts.desired, self.tolerance)

  def released(self, physics):
    """Whether neither the weld nor a finger pad holds the object."""
    return self.facts(physics).released

  def success(self, physics):
    return not self.obstacles.collided and all(self.placements_done(physics))

  def _rests(self, facts):
    """Whether the object `facts` describe rests released on its target."""
    return rewards.placed_at_rest(facts.object, facts.desired, facts.released, facts.speed,
                                  self.tolerance)

  def _succeeded(self, facts):
    """Whether the current placement's `facts` make the episode a success: it is the last,
    its object rests on its target (`current_facts` then says every earlier one does),
    and nothing touched an obstacle."""
    return not self.obstacles.collided and self._rests(facts)

  def failure_reason(self, physics):
    return self._failure(self.facts(physics))

  def _failure(self, facts):
    """Why the object, as `facts` find it, does not rest released on the goal ('' if it does)."""
    if self._succeeded(facts):
      return ''
    if self.obstacles.collided:
      return self.obstacles.reason()
    the = 'the object' if facts.name == model.OBJECT_BODY else f'object {facts.name!r}'
    if not facts.released:
      return failures.reason(failures.NOT_RELEASED, f'{the} is still held')
    if facts.speed >= rewards.REST_SPEED:
      return failures.reason(failures.MOVING, f'{the} still moves at {facts.speed:.3f} m/s')
    index = self._index_of[facts.name]
    on = self._placements[index][2]
    target = 'the goal' if on is None else f'its target, the top of {on!r},'
    d_xy, dz = rewards.offsets(facts.object, facts.desired)
    return failures.reason(
        failures.OFF_GOAL, f'{the} rests {d_xy:.4f} m from {target} horizontally (allowed'
                           f' {self.tolerance.xy:g}) and {dz:+.4f} m from its resting height'
                           f' (allowed {self.tolerance.z:g}){self._moved_text(index)}')

  def _moved_text(self, index):
    """'; ...' saying when the object of placement `index` was found moved off its target,
    and while which object was being placed ('' if it never rested there)."""
    if index not in self._moved:
      return ''
    time, by = self._moved[index]
    return f'; it had rested there, and was found moved at {time:.2f} s, while {by!r} was placed'

  def scene_observations(self, physics):
    """Returns the scripted variant's observations of the scene, each a new array, in the
    alphabetical order of their names (the order every flattening keeps)."""
    views = physics.views
    return {'end_effector_position': views.end_effector_position.copy(),
            'finger_opening': np.array([physics.finger_opening()]),
            'goal_position': views.goal_position.copy(),
            'joint_positions': views.joint_positions.copy(),
            'joint_velocities': views.joint_velocities.copy(),
            'object_orientation': views.object_quaternion.copy(),
            'object_position': views.object_position.copy(),
            'object_to_goal': views.goal_position - views.object_position}

  def episode_metrics(self, physics):
    """The episode's success, final distance, failure reason, obstacle contacts, and each value
    the episode's variation drew (by its label, `variation.Variation.draw`)."""
    success = bool(self.success(physics))
    return {'success': success, 'final_distance': physics.object_goal_distance(),
            'failure_reason': self.failure_reason(physics),
            'obstacle_contacts': self.obstacles.steps, **self._drawn}
