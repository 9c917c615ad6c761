"""Carry an object to a goal and set it down: the task classes behind pick_place and stack.

`PickPlaceTask` holds what the scripted and the agent variants share: the scene
(restored, or drawn at random, every episode), where the object must come to
rest, and the judgement of success. `ScriptedPickPlace` runs the chapter's
state machine in `before_step`; `AgentPickPlace` takes an agent's actions in
one of `actions.MODES`, rewards them (`rewards.REWARDS`) and packages the same
machine as its expert.

Success: the object has come to rest (slower than `rewards.REST_SPEED`),
released (no weld, no pad touching it), with its centre within the task's
tolerance of where it rests on the goal: horizontally within `tolerance.xy`
and vertically within `tolerance.z` of the goal plus its half-size, so the
judgement holds for every object size the task accepts.
"""

from typing import NamedTuple, Optional

import numpy as np

from cx4_suite import errors
from cx4_suite import follower
from cx4_suite import fsm
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import motion
from cx4_suite import plans
from cx4_suite import validation
from cx4_suite.tasks import actions as actions_lib
from cx4_suite.tasks import base
from cx4_suite.tasks import checks
from cx4_suite.tasks import common
from cx4_suite.tasks import experts
from cx4_suite.tasks import obstacles
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

SETTLE_TIME = 3.0  # s after DONE before success is judged (the chapter's 150 steps)
SUCCESS_DISTANCE = 0.03  # m, object centre to goal horizontally: the chapter's threshold
PLACE_HEIGHT_TOLERANCE = 0.005  # m, the object's bottom to the goal's height
TRACKING_LIMIT = 0.02  # m: a tool point farther than this behind its command has not kept up
AGENT_CLOSED_FRACTION = 0.2  # opening below this fraction of the travel counts as closed
AGENT_OPEN_FRACTION = 0.5  # opening above this fraction of the travel releases the weld

# Why an episode did not succeed: the kind before the colon of `failure_reason`.
FAILURES = {
    'grasp_missed': 'the closed fingers did not hold the object',
    'not_lifted': 'the object did not rise with the gripper in LIFT',
    'dropped': 'the object left the grasp while it was carried',
    'fingers_in_object': 'a finger pad sank into the object',
    'tracking': f'the tool point fell more than {TRACKING_LIMIT * 1000:g} mm behind its command',
    'timeout': 'the time limit ended the episode (in the state named)',
    'off_goal': 'the object came to rest off the goal (by the distance given)',
    'not_released': 'the episode ended with the object still held',
    'moving': 'the episode ended with the object still moving',
}


class StepFacts(NamedTuple):
  """What the judgement and the rewards of a step read, as plain values."""
  object: list  # m, the object's centre
  desired: list  # m, where it rests once placed
  tool: list  # m, the tool point
  contacts: tuple  # (left, right): whether each finger pad touches the object
  welded: bool  # the grasp weld is on
  speed: float  # m/s, the object's
  between: bool  # the object lies between the finger pads
  name: Optional[str] = None  # the object's, None for the scene's default


def _released(facts):
  """Whether neither the weld nor a finger pad holds the object."""
  return not facts.welded and not (facts.contacts[0] or facts.contacts[1])


def _desired(physics):
  """Where the object's centre rests once placed (m, three floats)."""
  desired = physics.views.goal_position.tolist()
  desired[2] += physics.object_half_size()
  return desired


def _desired_of(physics, placement):
  """Where `placement`'s object rests once placed (m, three floats): on its goal, or on top
  of the object it goes on."""
  obj, goal, on = placement
  if on is None:
    desired = physics.goal_position(goal).tolist()
  else:
    desired = physics.object_position(on).tolist()
    desired[2] += physics.object_half_size(on)
  desired[2] += physics.object_half_size(obj)
  return desired


def _fast_name(name, default):
  """None for the default object or goal (the physics' fast path), else `name`."""
  return None if name == default else name


def _placements(plan):
  """The plan's placements (object, goal, object it goes on), the default object and goal as
  None (see `_fast_name`); `on` is None for a placement on a goal."""
  return tuple((_fast_name(obj, model.OBJECT_BODY),
                None if goal is None else _fast_name(goal, model.GOAL_SITE), on)
               for obj, goal, on in plan.placements)


# The one-entry observations of each state and flag, copied into every observation.
_STATE_VALUES = {state: np.array([float(index)]) for state, index in fsm.STATE_INDEX.items()}
_FLAGS = {False: np.zeros(1), True: np.ones(1)}


class PickPlaceTask(base.Task):
  """Carry the object to the goal and set it down there."""

  def __init__(self, params, tolerance, randomize=False, support=None, random=None, plan=None,
               separation=scenes.MIN_SEPARATION):
    """Args:
      params: the `fsm.PickPlaceParams` of the motions (and of the expert).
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
    self._placements = _placements(self.plan)
    self._picked = tuple(dict.fromkeys(obj for obj, _, _ in self._placements))
    self._ik = None
    self._weld_data = None
    self._goals = None
    self._support_pose = None
    self._collision = None  # (obstacle, other geom, state, time) of the first contact
    self._obstacle_steps = 0

  def set_up(self, physics):
    """Builds the arm's IK solver; keeps the model's pristine welds and goals."""
    super().set_up(physics)
    self._ik = ik.arm_solver(physics)
    self._weld_data = physics.model.eq_data.copy()
    self._goals = {name: physics.goal_position(name) for name in physics.goal_names()}
    if self.support is not None:
      self._support_pose = physics.body_position(self.support)

  @property
  def solver(self):
    """The arm's `ik.DlsIkSolver` (None before `set_up`)."""
    return self._ik

  def initialize_episode(self, physics):
    physics.model.eq_data[:] = self._weld_data
    physics.release_welds()
    for name, position in self._goals.items():
      physics.set_goal_position(position, name)
    if self.randomize:
      if len(self._placements) == 1:
        self._randomize(physics)
      else:
        self._randomize_layout(physics)
    common.start_arm(physics, physics.home_arm_pose(), self.open_width(physics))
    physics.forward()
    self._collision = None
    self._obstacle_steps = 0
    self.start_episode(physics)
    super().initialize_episode(physics)

  def watch_obstacles(self, physics):
    """Counts a step in which the robot or the object touches an obstacle, and keeps the
    first such contact (the state named); subclasses call it after every step."""
    touching = physics.obstacle_contacts()
    if not touching:
      return
    self._obstacle_steps += 1
    if self._collision is None:
      obstacle, other = touching[0]
      self._collision = (physics.model.id2name(obstacle, 'geom'),
                         physics.model.id2name(other, 'geom'), self.state, physics.time())

  def _collision_reason(self):
    """The failure reason of the episode's first obstacle contact ('' without one)."""
    if self._collision is None:
      return ''
    obstacle, other, state, time = self._collision
    where = f' in {state}' if state is not None else ''
    return (f'collision: {other} touched obstacle {obstacle!r}{where} at {time:.2f} s'
            f' ({self._obstacle_steps} control steps in contact)')

  def _randomize(self, physics):
    object_xy, yaw, goal_xy = scenes.sample_scene(self.random)
    obj, goal, _ = self._placements[0]
    physics.set_object_pose([*object_xy, physics.object_half_size(obj)], yaw, obj)
    if self.support is not None:
      physics.set_body_pose(self.support, [*goal_xy, self._support_pose[2]], 0.0)
    physics.set_goal_position([*goal_xy, self._goals[plans.goal_name(goal)][2]], goal)

  def _randomize_layout(self, physics):
    """Draws every picked object's start and yaw, and every goal (a support goes with the
    default goal), at least `separation` apart."""
    goals = self.plan.goals()
    starts, ends = scenes.sample_layout(self.random, self._picked, goals, self.separation)
    for obj, (xy, yaw) in starts.items():
      physics.set_object_pose([*xy, physics.object_half_size(obj)], yaw, obj)
    for goal, xy in ends.items():
      physics.set_goal_position([*xy, self._goals[goal][2]], goal)
      if self.support is not None and goal == model.GOAL_SITE:
        physics.set_body_pose(self.support, [*xy, self._support_pose[2]], 0.0)

  @property
  def placements(self):
    """The (object, goal, object it goes on) of each placement success judges, in order;
    None names the scene's default object and goal."""
    return self._placements

  def current_placement(self, physics):
    """Returns the index of the first placement whose object does not yet rest released on
    its target (the last once all earlier ones do)."""
    last = len(self._placements) - 1
    for index in range(last):
      if not self._rests(self.facts(physics, index)):
        return index
    return last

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

  def facts(self, physics, index=None):
    """Returns the `StepFacts` of placement `index` (None: the current one) now, as plain
    values."""
    if len(self._placements) == 1 and self._placements[0] == (None, None, None):
      left, right, _ = physics.pad_contacts()
      views = physics.views
      return StepFacts(object=views.object_position.tolist(), desired=_desired(physics),
                       tool=views.end_effector_position.tolist(), contacts=(left, right),
                       welded=physics.weld_active(), speed=physics.object_speed(),
                       between=physics.object_between_fingers())
    if index is None:
      index = self.current_placement(physics)
    placement = self._placements[index]
    obj = placement[0]
    left, right, _ = physics.pad_contacts(obj)
    return StepFacts(object=physics.object_position(obj).tolist(),
                     desired=_desired_of(physics, placement),
                     tool=physics.views.end_effector_position.tolist(), contacts=(left, right),
                     welded=physics.weld_active(obj), speed=physics.object_speed(obj),
                     between=physics.object_between_fingers(obj),
                     name=plans.object_name(obj))

  def placed(self, physics):
    """Whether the object's centre lies within the tolerance of where it rests once placed."""
    facts = self.facts(physics)
    return rewards.placed(facts.object, facts.desired, self.tolerance)

  def released(self, physics):
    """Whether neither the weld nor a finger pad holds the object."""
    return _released(self.facts(physics))

  def success(self, physics):
    if len(self._placements) == 1:
      return self._succeeded(self.facts(physics))
    return self._collision is None and all(self.placements_done(physics))

  def _rests(self, facts):
    """Whether the object `facts` describe rests released on its target."""
    return rewards.placed_at_rest(facts.object, facts.desired, _released(facts), facts.speed,
                                  self.tolerance)

  def _succeeded(self, facts):
    """Whether the current placement's `facts` make the episode a success: it is the last,
    its object rests on its target (`current_placement` then says every earlier one does),
    and nothing touched an obstacle."""
    return self._collision is None and self._rests(facts)

  def failure_reason(self, physics):
    return self._failure(self.facts(physics))

  def _failure(self, facts):
    """Why the object, as `facts` find it, does not rest released on the goal ('' if it does)."""
    if self._succeeded(facts):
      return ''
    if self._collision is not None:
      return self._collision_reason()
    the = 'the object' if facts.name is None else f'object {facts.name!r}'
    if not _released(facts):
      return f'not_released: {the} is still held'
    if facts.speed >= rewards.REST_SPEED:
      return f'moving: {the} still moves at {facts.speed:.3f} m/s'
    d_xy, dz = rewards.offsets(facts.object, facts.desired)
    return (f'off_goal: {the} rests {d_xy:.4f} m from the goal horizontally (allowed'
            f' {self.tolerance.xy:g}) and {dz:+.4f} m from its resting height (allowed'
            f' {self.tolerance.z:g})')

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
    success = bool(self.success(physics))
    return {'success': success, 'final_distance': physics.object_goal_distance(),
            'failure_reason': self.failure_reason(physics),
            'obstacle_contacts': self._obstacle_steps}


class ScriptedPickPlace(PickPlaceTask):
  """The chapter's state machine carries the object; the action spec is empty."""

  def __init__(self, params, tolerance, randomize=False, support=None, settle_time=SETTLE_TIME,
               random=None, plan=None, separation=scenes.MIN_SEPARATION):
    super().__init__(params, tolerance, randomize, support, random, plan, separation)
    self._settle_steps = motion.steps_of(settle_time, common.CONTROL_TIMESTEP)
    self._machine = fsm.Machine(params, common.CONTROL_TIMESTEP, self.plan)
    self._follower = None
    self._settled = 0
    self._worst_tracking = 0.0
    self._done_time = None

  @property
  def state(self):
    """The state machine's state ('APPROACH' before the first episode)."""
    return self._machine.state

  @property
  def commanded_position(self):
    return self._machine.commanded_position

  @property
  def follower(self):
    """The `follower.IkFollower` that turns the machine's commands into joint targets."""
    return self._follower

  @property
  def _finished(self):
    """Whether the machine is done and the object has had the settle time since."""
    return self._machine.done and self._settled >= self._settle_steps

  def set_up(self, physics):
    super().set_up(physics)
    self._follower = follower.IkFollower(self.solver, self.params.tool_axis)

  def start_episode(self, physics):
    if self.randomize:  # a fixed scene was checked when the task was made
      checks.check_reachable(self.solver, self.params, physics, checks.Origins(), self.plan)
    self._follower.reset(physics.arm_joint_positions())
    self._machine.reset(physics, self.open_width(physics))
    self._settled = 0
    self._worst_tracking = 0.0
    self._done_time = None

  def action_spec(self, physics):
    return common.NO_ACTION

  def before_step(self, action, physics):
    common.CHECK_NO_ACTION(action)
    command = self._machine.step(physics)
    physics.set_arm_targets(self._follower.follow(command))
    physics.set_gripper_opening(command.gripper_opening)
    if command.activate_weld:
      physics.activate_weld(command.object_name)
    if command.release_weld:
      physics.release_weld(command.object_name)

  def after_step(self, physics):
    if physics.obstacle_geom_ids:
      self.watch_obstacles(physics)
    machine = self._machine
    if machine.moving:
      x, y, z = (physics.views.end_effector_position - machine.commanded_position).tolist()
      error = (x * x + y * y + z * z) ** 0.5
      if error > self._worst_tracking:
        self._worst_tracking = error
    if machine.done:
      if self._done_time is None:
        self._done_time = round(float(physics.data.time), 9)
      self._settled += 1
    super().after_step(physics)

  def get_observation(self, physics):
    obs = self.scene_observations(physics)
    obs['state'] = _STATE_VALUES[self._machine.state].copy()
    obs['weld_active'] = _FLAGS[physics.weld_active()].copy()
    return obs

  def get_reward(self, physics):
    return rewards.object_on_goal(physics.object_goal_distance(), SUCCESS_DISTANCE)

  def get_termination(self, physics):
    if self._machine.failed or self._finished:
      return 0.0
    return None

  def success(self, physics):
    """Whether the machine is done, the object settled, and it rests on the goal, released."""
    return self._finished and super().success(physics)

  def failure_reason(self, physics):
    machine = self._machine
    facts = self.facts(physics)
    if self._finished and self._succeeded(facts):
      return ''
    if self._collision is not None:
      return self._collision_reason()
    if machine.failed:
      return machine.failure_reason
    if self._worst_tracking > TRACKING_LIMIT:
      return (f'tracking: the tool point fell {self._worst_tracking * 1000:.1f} mm behind its'
              f' command (allowed {TRACKING_LIMIT * 1000:g} mm)')
    if not self._finished:
      return f'timeout: in {machine.state} at {physics.data.time:.2f} s'
    return self._failure(facts)

  def episode_metrics(self, physics):
    metrics = super().episode_metrics(physics)
    machine = self._machine
    metrics.update(
        final_state=machine.state,
        states=','.join(machine.visited),
        ik_failures=int(self._follower.ik_failures),
        worst_ik_error_mm=1000.0 * self._follower.worst_ik_error,
        worst_tracking_error_mm=1000.0 * self._worst_tracking,
        cycle_time=self._done_time if self._done_time is not None else float('nan'))
    return metrics


class AgentPickPlace(PickPlaceTask, base.AgentTask):
  """An agent carries the object: joint targets or Cartesian steps, dense or sparse reward.

  With a weld grasp the weld closes when the closed gripper holds the object
  between its fingers (opening below AGENT_CLOSED_FRACTION of the travel) and
  opens when the gripper opens past AGENT_OPEN_FRACTION.
  """

  def __init__(self, params, tolerance, action='joint', reward='dense',
               terminate_on_success=True, randomize=False, support=None, random=None,
               plan=None, separation=scenes.MIN_SEPARATION):
    super().__init__(params, tolerance, randomize, support, random, plan, separation)
    self.action = action
    self.reward = reward
    self.terminate_on_success = terminate_on_success
    self._reward = rewards.FUNCTIONS[reward]
    self._step_facts = None
    self._current_index = 0

  def start_episode(self, physics):
    self._actions.reset(physics)
    self._step_facts = None

  def before_step(self, action, physics):
    action = self._actions.check(action)
    opening = self._actions.apply(action, physics)
    if self.params.grasp == 'weld':
      self._weld(physics, opening)

  def _weld(self, physics, opening):
    """Switches the weld of a picked object between the closed fingers on, and a weld off
    once the fingers open."""
    travel = self._actions.travel
    for name in self._picked:
      if physics.weld_active(name):
        if opening > AGENT_OPEN_FRACTION * travel:
          physics.release_weld(name)
        return
    if opening < AGENT_CLOSED_FRACTION * travel:
      for name in self._picked:
        if physics.object_between_fingers(name):
          physics.activate_weld(name)
          return

  def _held(self, facts):
    """Whether the gripper holds the object: the weld is on, or both pads squeeze it."""
    return facts.welded or (facts.contacts[0] and facts.contacts[1] and facts.between)

  def reward_terms(self, physics):
    """Returns the step's `rewards.RewardTerms`."""
    return self._terms(self.facts(physics), physics)

  def _terms(self, facts, physics):
    ox, oy, oz = facts.object
    tx, ty, tz = facts.tool
    dz = tz - oz - self.params.grasp_height
    reach = ((tx - ox) ** 2 + (ty - oy) ** 2 + dz * dz) ** 0.5
    closure = 0.0
    if facts.between:
      closure = max(0.0, 1.0 - physics.finger_opening() / self._actions.travel)
    held = self._held(facts)
    return rewards.RewardTerms(reach_distance=reach, closure=closure, held=held,
                               released=_released(facts), object_speed=facts.speed,
                               collided=self._collision is not None)

  def after_step(self, physics):
    if physics.obstacle_geom_ids:
      self.watch_obstacles(physics)
    self._gather(physics)
    super().after_step(physics)

  def _current(self, physics):
    """The facts `after_step` gathered, if the physics has not stepped since; else anew."""
    if self._step_facts is None or self._step_facts[0] != physics.time():
      self._gather(physics)
    return self._step_facts[1]

  def _gather(self, physics):
    """Keeps the facts of the current placement now, and its index."""
    index = 0 if len(self._placements) == 1 else self.current_placement(physics)
    self._current_index = index
    self._step_facts = (physics.time(), self.facts(physics, index))

  def get_observation(self, physics):
    """Returns what the agent sees, in the alphabetical order of the names: the robot, the
    object and the goal's floor position (its height is the scene's constant), the action
    mode's references (`ee_delta`), and whether the grasp holds: the weld's flag, or for
    a friction grasp each pad's contact."""
    views = physics.views
    facts = self._current(physics)
    obs = {'end_effector_position': views.end_effector_position.copy(),
           'end_effector_velocity': physics.end_effector_velocity(),
           'finger_axis': physics.finger_axis()[:2],
           'finger_opening': np.array([physics.finger_opening()]),
           'goal_xy': views.goal_position[:2].copy(),
           'gripper_to_object': views.object_position - views.end_effector_position,
           'joint_positions': views.joint_positions.copy(),
           'joint_velocities': views.joint_velocities.copy(),
           'object_orientation': views.object_quaternion.copy(),
           'object_position': views.object_position.copy(),
           'object_to_goal': views.goal_position - views.object_position}
    if self.params.grasp == 'weld':
      obs['weld_active'] = np.array([facts.welded], dtype=float)
    else:
      obs['finger_contacts'] = np.array(facts.contacts, dtype=float)
    obs.update(self._actions.observations())
    return dict(sorted(obs.items()))

  def get_reward(self, physics):
    facts = self._current(physics)
    if self._succeeded(facts):
      return 1.0 + self.success_bonus(physics)
    return self._reward(facts.object, facts.desired, self._terms(facts, physics), self.tolerance)

  def get_termination(self, physics):
    if self.terminate_on_success and self._succeeded(self._current(physics)):
      return 0.0
    return None

  def failure_reason(self, physics):
    reason = super().failure_reason(physics)
    if reason and not self.steps_left(physics):
      return f'timeout: the time limit ended the episode at {physics.time():.2f} s; {reason}'
    return reason

  def success_measures(self, physics):
    """Returns the distances success is judged on (m): the object's centre from where it
    rests once placed, horizontally and vertically."""
    facts = self._current(physics)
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
    as a dict, and the steps the time limit leaves (a success's bonus)."""
    info = self.reward_terms(physics)._asdict()
    info['steps_left'] = self.steps_left(physics)
    return info

  def compute_reward(self, achieved_goal, desired_goal, info):
    """Returns the reward of achieved and desired goals, (3,) or (n, 3), with the `goal_info`
    dict of each step (one dict, or n of them): equal to the step's reward for its own goals."""
    infos = [info] if isinstance(info, dict) else list(info)
    terms = [rewards.RewardTerms(**{name: entry[name] for name in rewards.RewardTerms._fields})
             for entry in infos]
    steps_left = self.recorded_bonuses(infos)
    if np.ndim(achieved_goal) == 1:
      terms, steps_left = terms[0], steps_left[0]
    return rewards.batch(self._reward, achieved_goal, desired_goal, terms, self.tolerance,
                         steps_left)

  def expert_policy(self, physics):
    return experts.PickPlaceExpert(self, physics)


class AgentPlaceSequence(AgentPickPlace):
  """An agent places several objects, each on its own target, in the plan's order.

  It observes what `AgentPickPlace` shows, of the object whose turn it is (the
  first that does not yet rest released on its target), and `objects_placed`,
  one flag a placement. The dense reward is (k + r) / n with k of the n objects
  placed and r the one-object reward of the current one (below 1); success, every
  object placed, pays as one object's. There is no goal-conditioned form: the
  goal is several positions.
  """

  achieved_goal = desired_goal = goal_info = compute_reward = None

  def get_observation(self, physics):
    facts = self._current(physics)
    index = self._current_index
    obj = self._placements[index][0]
    views = physics.views
    position = np.array(facts.object)
    goal = np.array(facts.desired)
    goal[2] -= physics.object_half_size(obj)
    done = [float(index > i) for i in range(len(self._placements))]
    obs = {'end_effector_position': views.end_effector_position.copy(),
           'end_effector_velocity': physics.end_effector_velocity(),
           'finger_axis': physics.finger_axis()[:2],
           'finger_opening': np.array([physics.finger_opening()]),
           'goal_xy': goal[:2].copy(),
           'gripper_to_object': position - views.end_effector_position,
           'joint_positions': views.joint_positions.copy(),
           'joint_velocities': views.joint_velocities.copy(),
           'object_orientation': physics.object_quaternion(obj),
           'object_position': position,
           'object_to_goal': goal - position,
           'objects_placed': np.array(done)}
    if self.params.grasp == 'weld':
      obs['weld_active'] = np.array([facts.welded], dtype=float)
    else:
      obs['finger_contacts'] = np.array(facts.contacts, dtype=float)
    obs.update(self._actions.observations())
    return dict(sorted(obs.items()))

  def get_reward(self, physics):
    facts = self._current(physics)
    if self._succeeded(facts):
      return 1.0 + self.success_bonus(physics)
    one = self._reward(facts.object, facts.desired, self._terms(facts, physics), self.tolerance)
    return (self._current_index + one) / len(self._placements)

  def object_half_sizes(self, physics):
    """Returns each placement's object half-size (m), in order."""
    return [physics.object_half_size(obj) for obj, _, _ in self._placements]


def _check_agent_only(**values):
  """Refuses an agent's parameter set away from its default on a scripted task."""
  for name, (value, default) in values.items():
    if value != default:
      raise errors.InvalidParameterError(
          f'{name}={value!r} applies to an agent only, and the state machine drives this'
          f" task (controller='scripted'): pass controller='agent' with it, or leave"
          f' {name} at its default {default!r}', parameter=name, value=value)


def _check_goals_apart(physics, tolerance, placements):
  """Refuses a fixed goal within the success tolerance of its object's start: such an
  episode would succeed before anything moved."""
  for obj, goal, on in placements:
    if on is not None:
      continue
    start, end = physics.object_position(obj), physics.goal_position(goal)
    apart = float(np.hypot(*(end - start)[:2]))
    if apart <= tolerance.xy:
      parameter = 'goal' if goal is None else f'goal {goal!r}'
      whose = "the object's" if obj is None else f'object {obj!r}\'s'
      raise errors.InvalidParameterError(
          f'the {parameter} {np.round(end, 4).tolist()} m lies {apart:.4f} m from {whose} start'
          f' {np.round(start, 4).tolist()} m, within the success'
          f' tolerance {tolerance.xy:g} m: the episode would succeed before anything moved;'
          f' place the goal at least {scenes.MIN_SEPARATION:g} m away (as randomised scenes do)',
          parameter='goal', value=end)


def build(physics, params, tolerance, names, controller, action, reward, terminate_on_success,
          randomize, settle_time, time_limit, random, environment_kwargs, support=None,
          plan=None, separation=scenes.MIN_SEPARATION):
  """Checks the plan on `physics` and returns the pick-and-place environment.

  Args:
    physics: the task's composed physics.
    params: the `fsm.PickPlaceParams`.
    tolerance: the `rewards.Tolerance` of success.
    names: the `checks.Origins` the errors name.
    controller: 'scripted' or 'agent'.
    action, reward, terminate_on_success: an agent's action mode, reward, and
      whether its episodes end on success.
    randomize: whether every episode draws its scene.
    settle_time, time_limit: s, whole numbers of control steps.
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: for `control.Environment`.
    support: None when the goal lies on the floor, else the free body it lies on.
    plan: the `plans.Plan` (None: the chapter's pick and place of the scene's object).
    separation: m between every two objects and goals of a randomised scene.

  Raises:
    InfeasibleGraspError, InvalidParameterError, UnreachableTargetError: for a
      plan that cannot succeed (see `tasks.checks`).
  """
  plan = plans.pick_and_place() if plan is None else plan
  validation.choice('action', action, actions_lib.MODES)
  validation.choice('reward', reward, rewards.REWARDS)
  terminate_on_success = validation.boolean('terminate_on_success', terminate_on_success)
  if controller == 'scripted':
    _check_agent_only(action=(action, 'joint'), reward=(reward, 'dense'),
                      terminate_on_success=(terminate_on_success, True))
  randomize = validation.boolean('randomize', randomize)
  common.check_environment_kwargs(environment_kwargs)
  for name in plan.objects():
    obj = _fast_name(name, model.OBJECT_BODY)
    origin = names if obj is None else checks.object_origins(name)
    checks.check_grasp(physics, params.grasp, origin, obj)
    checks.check_clearances(params, physics, origin, obj)
  checks.check_lift(params, common.CONTROL_TIMESTEP)
  for goal in plan.goals():
    if goal == model.GOAL_SITE and support is not None:
      top = physics.body_position(support)[2] + physics.model.geom_size[
          physics.model.name2id(f'{support}_geom', 'geom')][2]
      checks.check_goal_supported(physics, top, names, f'the top of {support}')
    else:
      checks.check_goal_supported(physics, 0.0, names, goal=_fast_name(goal, model.GOAL_SITE))
  placements = _placements(plan)
  if not randomize:
    _check_goals_apart(physics, tolerance, placements)
  kinds = dict(randomize=randomize, support=support, random=random, plan=plan,
               separation=separation)
  if controller == 'scripted':
    task = ScriptedPickPlace(params, tolerance, settle_time=settle_time, **kinds)
  elif len(placements) == 1:
    task = AgentPickPlace(params, tolerance, action, reward, terminate_on_success, **kinds)
  else:
    task = AgentPlaceSequence(params, tolerance, action, reward, terminate_on_success, **kinds)
  env = common.environment(physics, task, time_limit, environment_kwargs)
  common.start_arm(physics, physics.home_arm_pose(), task.open_width(physics))
  physics.forward()
  checks.check_reachable(task.solver, params, physics, names, plan)
  layouts = [plans.layout(physics, plan)]
  if randomize:
    layouts = scenes.random_layouts(physics, plan, separation)
    obstacles.check_region(physics, scenes.scene_points())
  obstacles.check_start(physics, support)
  obstacles.check_plan(physics, params, layouts, plan)
  if controller == 'scripted':
    checks.check_plan_time(params, physics, layouts, time_limit, settle_time,
                           common.CONTROL_TIMESTEP, plan)
  return env

