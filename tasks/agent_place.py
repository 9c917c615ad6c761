"""The agents' pick-and-place: an agent carries one object, or several in turn, to its goal.

`AgentPickPlace` takes an agent's actions in one of `actions.MODES`, rewards
them (`rewards.REWARDS`: the staged dense reward or the sparse one, paid as
`rewards.paid` pays every agent), offers the goal-conditioned form, and packages
an expert (`experts.PickPlaceExpert`, a scripted controller that decides from the
observation); `AgentPlaceSequence` is the same for a plan of several placements.
Both judge success as `manipulation.PickPlaceTask` does: by where the object rests,
so a cube pushed onto its goal and left there succeeds too.
"""

import math
from typing import NamedTuple

import numpy as np

from cx4_suite import failures
from cx4_suite import model
from cx4_suite.tasks import base
from cx4_suite.tasks import experts
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import observations
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

AGENT_CLOSED_FRACTION = 0.2  # fingers closing past this fraction of the travel grasp
AGENT_OPEN_FRACTION = 0.5  # a commanded opening above this fraction of the travel releases
# The chapter's one placement: the scene's own object onto its own goal.
CHAPTER_PLACEMENT = ((model.OBJECT_BODY, model.GOAL_SITE, None),)


class StepReading(NamedTuple):
  """What a step's reward, observation and termination are made of, read once."""
  time: float  # s, the physics' when it was read
  facts: manipulation.StepFacts  # of the current placement
  opening: float  # m, the fingers' measured opening
  values: np.ndarray  # the step's observation array (`observations.PickPlaceObservations`)
  floats: list  # its read entries, as floats


class AgentPickPlace(manipulation.PickPlaceTask, base.AgentTask):
  """An agent carries the object: joint targets or Cartesian steps, dense or sparse reward.

  With a weld grasp the weld switches on as the chapter's GRASP switches it on:
  when the fingers close around the object, i.e. on the step their opening
  passes below AGENT_CLOSED_FRACTION of the travel with the object between the
  pads. Fingers that were already closed never weld what they come to touch, so
  pushing with closed fingers is no grasp (the pads of the chapter's 4 cm closed
  gap cannot touch its 1.5 cm cube, so a grasp cannot ask them to). The weld
  switches off once the commanded opening passes AGENT_OPEN_FRACTION.
  """

  # The observations that show the goal: the goal-conditioned form leaves them out of its
  # 'observation', its 'desired_goal' being where the object rests once placed.
  goal_observations = ('goal_xy', 'object_to_goal')

  def __init__(self, params, tolerance, action='joint', reward='dense',
               terminate_on_success=True, randomize=False, support=None, random=None,
               plan=None, separation=scenes.MIN_SEPARATION):
    super().__init__(params, tolerance, randomize, support, random, plan, separation)
    self.action = action
    self.reward = reward
    self.terminate_on_success = terminate_on_success
    self._reward = rewards.FUNCTIONS[reward]
    self._step_succeeded = False
    self._current_index = 0
    self._opening = 0.0  # m, the fingers' measured opening after the last step

  def start_episode(self, physics):
    self._actions.reset(physics)
    self._step = None
    self._opening = physics.finger_opening()

  def set_up(self, physics):
    super().set_up(physics)
    # m: a commanded opening above this releases the weld, and fingers closing past
    # `_closed` grasp (never, for a friction grasp)
    self._release_above, self._closed = math.inf, -math.inf
    if self.params.grasp == 'weld':
      self._release_above = AGENT_OPEN_FRACTION * self._actions.travel
      self._closed = AGENT_CLOSED_FRACTION * self._actions.travel

  def before_step(self, action, physics):
    actions = self._actions
    if actions.apply(actions.check(action), physics) > self._release_above:
      for name in self._picked:
        physics.release_weld(name)

  def _grasp(self, physics):
    """Switches on the weld of a picked object the fingers closed around this step, unless
    one is welded already."""
    if any(physics.weld_active(name) for name in self._picked):
      return
    for name in self._picked:
      if physics.object_between_fingers(name):
        physics.activate_weld(name)
        return

  def _held(self, facts):
    """Whether the gripper holds the object: the weld is on, or both pads squeeze it."""
    return facts.welded or (facts.contacts[0] and facts.contacts[1] and facts.between)

  def reward_terms(self, physics):
    """Returns the step's `rewards.RewardTerms`."""
    return self._terms(self.facts(physics), physics.finger_opening())

  def _terms(self, facts, opening):
    """The `rewards.RewardTerms` of `facts` with the fingers `opening` (m)."""
    ox, oy, oz = facts.object
    tx, ty, tz = facts.tool
    dz = tz - oz - self.params.grasp_height
    reach = ((tx - ox) ** 2 + (ty - oy) ** 2 + dz * dz) ** 0.5
    closure = 0.0
    if facts.between:
      closure = max(0.0, 1.0 - opening / self._actions.travel)
    held = self._held(facts)
    return rewards.RewardTerms(reach, closure, held, facts.released, facts.speed,
                               self.obstacles.collided)

  def after_step(self, physics):
    if physics.obstacle_geom_ids:
      self.watch_obstacles(physics)
    opening = physics.finger_opening()  # the step's one reading, kept with its facts
    before, self._opening = self._opening, opening
    if before >= self._closed > opening:
      self._grasp(physics)
    self._gather(physics, opening)
    super().after_step(physics)

  def step_success(self, physics):
    del physics  # `_gather` judged the step
    return self._step_succeeded

  def _current(self, physics):
    """The `StepReading` `after_step` gathered, if the physics has not stepped since; else
    anew."""
    step = self._step
    if step is None or step.time != physics.time():
      self._gather(physics, physics.finger_opening())
      step = self._step
    return step

  def _gather(self, physics, opening):
    """Keeps the `StepReading` of the current placement now (the fingers `opening`, m), its
    index and whether its facts succeed."""
    observer = self._observer
    if observer is None or observer.views is not physics.views:
      flag = 'weld_active' if self.params.grasp == 'weld' else 'finger_contacts'
      observer = self._observer = observations.PickPlaceObservations(
          physics, flag, self._actions.observation_sizes, self.more_sizes)
    if len(self._placements) == 1:
      values, floats = observer.read(self._placements[0][0])
      index, facts = 0, self.facts(physics, 0, floats)
    else:
      index, facts = self.current_facts(physics)
      values, floats = observer.read(facts.name)
    self._current_index = index
    self._step = StepReading(physics.time(), facts, opening, values, floats)
    self._step_succeeded = self._succeeded(facts)

  def get_observation(self, physics):
    """Returns what the agent sees, in the alphabetical order of the names: the robot, the
    object and the goal's floor position (its height is the scene's constant), the action
    mode's references (`ee_delta`), and whether the grasp holds: the weld's flag, or for
    a friction grasp each pad's contact (`observations.PickPlaceObservations`)."""
    return self._observe(self._to_observe(physics), physics.views.goal_position.tolist())

  def _to_observe(self, physics):
    """Returns the `StepReading` an observation is made of: the step's own, the first time;
    read anew after that (the physics may have changed, and each observation's arrays are
    its own)."""
    step = self._current(physics)
    if step is self._observed:
      self._gather(physics, physics.finger_opening())
      step = self._step
    self._observed = step
    return step

  def _observe(self, step, goal, more_values=()):
    """The observations of the `StepReading` `step`, its object's `goal` (m) and the task's
    `more_values` (`more_sizes`) given."""
    facts = step.facts
    if self.params.grasp == 'weld':
      flags = (1.0 if facts.welded else 0.0,)
    else:
      flags = facts.contacts
    return self._observer.observe(facts, step.values, step.floats, goal, step.opening, flags,
                                  self._actions.observation_values(), more_values)

  more_sizes = ()  # (name, size) of the observations a subclass adds
  _observer = None  # the `observations.PickPlaceObservations` of the physics' data
  _observed = None  # the `StepReading` whose array an observation was last made of
  _step = None  # the `StepReading` of the last step (a copy has none: it reads again)

  def __getstate__(self):
    """Returns the state without the observer, whose views of the physics' data a copy
    would detach, and without the step it read: a copy reads its own physics again."""
    state = self.__dict__.copy()
    for name in ('_observer', '_step', '_observed'):
      state.pop(name, None)
    return state

  def get_reward(self, physics):
    step = self._current(physics)
    facts = step.facts
    return rewards.paid_by(self._reward, facts.object, facts.desired,
                           self._terms(facts, step.opening), self.tolerance,
                           self.terminate_on_success)

  def get_termination(self, physics):
    if self.terminate_on_success:
      self._current(physics)  # `_step_succeeded` is of the current step's facts
      if self._step_succeeded:
        return 0.0
    return None

  def failure_reason(self, physics):
    reason = super().failure_reason(physics)
    if reason and not self.steps_left(physics) and not self.obstacles.collided:
      return failures.reason(
          failures.TIMEOUT, f'the time limit ended the episode at {physics.time():.2f} s; {reason}')
    return reason

  def success_measures(self, physics):
    """Returns the distances success is judged on (m): the object's centre from where it
    rests once placed, horizontally and vertically."""
    facts = self._current(physics).facts
    d_xy, dz = rewards.offsets(facts.object, facts.desired)
    return {'goal_distance_xy': d_xy, 'goal_height_error': dz}

  def achieved_goal(self, physics):
    """Returns the goal-conditioned form's achieved goal: the object's centre (m)."""
    return physics.object_position()

  def desired_goal(self, physics):
    """Returns the goal-conditioned form's desired goal: where the object's centre rests once
    placed (m)."""
    return self.desired_position(physics)

  def goal_info(self, physics):
    """Returns what `compute_reward` needs besides the goals: the step's `rewards.RewardTerms`
    as a dict."""
    return self.reward_terms(physics)._asdict()

  def compute_reward(self, achieved_goal, desired_goal, info):
    """Returns the reward of achieved and desired goals, (3,) or (n, 3), with the `goal_info`
    dict of each step (one dict, or n of them): equal to the step's reward for its own goals."""
    infos = [info] if isinstance(info, dict) else list(info)
    terms = [rewards.RewardTerms(**{name: entry[name] for name in rewards.RewardTerms._fields})
             for entry in infos]
    if np.ndim(achieved_goal) == 1:
      terms = terms[0]
    return rewards.batch(self._reward, achieved_goal, desired_goal, terms, self.tolerance,
                         self.terminate_on_success)

  def episode_metrics(self, physics):
    return {**super().episode_metrics(physics), **self.success_metrics()}

  def expert_policy(self, physics):
    return experts.PickPlaceExpert(self, physics)


class AgentPlaceSequence(AgentPickPlace):
  """An agent places several objects, each on its own target, in the plan's order.

  It observes what `AgentPickPlace` shows, of the object whose turn it is (the
  first that does not yet rest released on its target), and `objects_placed`,
  one flag a placement. The dense reward is (k + r) / n with k of the n objects
  placed and r the one-object reward of the current one (below 1) short of success,
  paid as `rewards.paid` pays every agent. There is no goal-conditioned form: the
  goal is several positions.
  """

  achieved_goal = desired_goal = goal_info = compute_reward = None

  @property
  def more_sizes(self):
    """One `objects_placed` flag a placement."""
    return (('objects_placed', len(self._placements)),)

  def get_observation(self, physics):
    step = self._to_observe(physics)
    index = self._current_index
    goal = list(step.facts.desired)
    goal[2] -= physics.object_half_size(step.facts.name)
    placed = [float(index > i) for i in range(len(self._placements))]
    return self._observe(step, goal, placed)

  def get_reward(self, physics):
    step = self._current(physics)
    facts = step.facts
    one = self._reward(facts.object, facts.desired, self._terms(facts, step.opening),
                       self.tolerance)
    shaping = (self._current_index + one) / len(self._placements)
    return rewards.paid(self._succeeded(facts), shaping, self.terminate_on_success)

  def object_half_sizes(self, physics):
    """Returns each placement's object half-size (m), in order."""
    return [physics.object_half_size(obj) for obj, _, _ in self._placements]
