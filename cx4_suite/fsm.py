"""The scripted machine: runs a plan (`cx4_suite.plans`) state by state, a control step at a time.

The chapter's pick-and-place is the plan `pick() + place()`: fourteen states,
seven motions and gripper actions (APPROACH, DESCEND, GRASP, LIFT, MOVE, PLACE,
RELEASE), six dwells (DWELL_A .. DWELL_F) between them, and DONE. Other plans
run the same states for each object they pick and place, and MOVE_TO, RETREAT
and WAIT for their other primitives; FAILED ends an episode whose grasp did not
hold, whose object did not rise in LIFT or was lost, or whose wait(until=...)
ran out of time (`failure_reason` says which). Each motion is a straight Cartesian
`motion.Segment` timed by a profile of `trajectory.PROFILES` (the chapter's
trapezoid by default); a dwell holds the last joint targets; the gripper
closes and opens along a smoothstep. How an object is held (the chapter's
weld, or friction) is a strategy of `cx4_suite.grasp`, one per picked object.

Where each motion goes and how long every state lasts is the plan's geometry
(`geometry.motion_target`, `timing.segment`, `timing.state_steps`), which the
load-time checks walk too. A motion's commands are worked out when it starts,
from the physics then; a control step takes the next and reads from the physics
only what can end its state early (a grasp that holds or is lost, the lift's
judgement, an object come to rest).

The machine reads the physics and returns a Cartesian `Command` each control
step; it writes nothing. `follower.IkFollower` turns commands into joint
targets. It drives the scripted tasks only: the agent tasks' packaged expert is a
controller of its own (`tasks.experts`), which decides from the observation
alone, since the machine counts dwells and grip steps and remembers the grasp's
offset, which no observation shows. Changing the machine changes no expert.
"""

import dataclasses
from typing import NamedTuple, Optional

import numpy as np

from cx4_suite import errors
from cx4_suite import failures
from cx4_suite import grasp as grasp_lib
from cx4_suite import model
from cx4_suite import motion
from cx4_suite import plans
from cx4_suite import trajectory
from cx4_suite import validation
from cx4_suite.plans import geometry
from cx4_suite.plans import timing
from cx4_suite.plans import (APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT,
                             DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE, MOVE_TO,
                             RETREAT, WAIT)

STATES = plans.pick_and_place().states  # the chapter's fourteen
FAILED = 'FAILED'  # a grasp missed, an object not lifted or lost, a wait timed out
# The chapter's states keep their indices; the other primitives' follow FAILED.
STATE_INDEX = {name: i for i, name in enumerate(STATES + (FAILED, MOVE_TO, RETREAT, WAIT))}
MOTIONS = plans.MOTIONS

MAX_LIFT_HEIGHT = 0.5  # m, the highest lift_height a plan takes
LIFT_FOLLOW_FRACTION = 0.5  # of the gripper's rise the object must share by the end of LIFT
_TIMED = plans.DWELLS + (WAIT,)  # the states that hold still for a number of steps


@dataclasses.dataclass(frozen=True)
class PickPlaceParams:
  """Parameters of the scripted pick-and-place; defaults are the chapter's (21.5).

  Durations are checked against the control step by the tasks, which know it.
  """
  profile: str = 'trapezoid'  # of every motion, a name of trajectory.PROFILES
  v_max: float = motion.V_MAX  # m/s, cruise speed of every motion
  a_max: float = motion.A_MAX  # m/s^2
  j_max: float = motion.J_MAX  # m/s^3, for the profiles that limit jerk
  approach_height: float = 0.055  # m, tool point above the object centre after APPROACH
  grasp_height: float = 0.015  # m, tool point above the object centre when grasping
  lift_height: float = 0.12  # m, straight up after the grasp
  carry_height: float = 0.12  # m, tool point above the goal at the end of MOVE
  dwell: float = 0.5  # s, length of each dwell
  grip_time: float = 0.6  # s, to close or open the gripper
  tool_axis: Optional[tuple] = model.TOP_DOWN_AXIS  # world direction of the tool; None: any
  grasp: str = 'weld'  # 'weld' (the chapter's) or 'friction': the fingers squeeze the object

  def __post_init__(self):
    motion.check_profile(self.profile)
    motion.check_limits(self.v_max, self.a_max, self.j_max)
    validation.number_in_range('approach_height', self.approach_height, 0.0, 0.5, True)
    validation.number_in_range('grasp_height', self.grasp_height, -0.1, 0.2, True)
    validation.number_in_range('lift_height', self.lift_height, 0.0, MAX_LIFT_HEIGHT)
    validation.number_in_range('carry_height', self.carry_height, 0.0, 0.5)
    validation.number_in_range('dwell', self.dwell, 0.0, 10.0, True)
    validation.positive('grip_time', self.grip_time, 10.0)
    validation.choice('grasp', self.grasp, tuple(grasp_lib.GRASPS))
    if self.grasp == 'friction' and self.tool_axis is None:
      raise errors.InvalidParameterError('a friction grasp needs a tool_axis, got None')
    if self.tool_axis is not None:
      axis = validation.vector('tool_axis', self.tool_axis, 3)
      if np.linalg.norm(axis) < 1e-9:
        raise errors.InvalidParameterError(f'tool_axis must be non-zero, got {self.tool_axis!r}')

  @property
  def limits(self):
    return (self.v_max, self.a_max, self.j_max)


class Command(NamedTuple):
  """What the machine asks of the arm for the next control step."""
  position: np.ndarray  # m, the tool point's target (the last one through dwells and grips)
  solve: bool  # a new target this step: follow it through IK; else hold the joint targets
  segment: Optional[motion.Segment]  # the motion being followed, or None
  step: int  # control steps into `segment` (1 on its first)
  finger_axis: Optional[np.ndarray]  # world direction for the fingers to separate along
  gripper_opening: float  # m, target of both fingers
  activate_weld: bool  # switch the object's grasp weld on now, in the current relative pose
  release_weld: bool  # switch the grasp weld off now
  object_name: Optional[str] = None  # whose weld: the object picked or carried (None: default)


class _Stage(NamedTuple):
  """One state of a plan, as the machine runs it."""
  state: str
  primitive: Optional[plans.Primitive]  # None for DONE
  steps: int  # control steps a dwell, a grip or a wait lasts (a conditional wait: at most)
  grasp: Optional[grasp_lib.Grasp]  # a pick's strategy, on its states; else None


class Machine:
  """Runs a plan's states, one `step` per control step.

  What a state will command is worked out when it starts: a motion's commands
  for every step of its segment, a grip's openings; a control step then takes
  the next one and reads from the physics only what can end the state early
  (a grasp that holds or is lost, an object come to rest).

  Attributes:
    plan: the `plans.Plan` it runs.
    state: the current state's name.
    visited: the states entered so far, in order.
    moving: whether the current state is a motion.
    done, failed: whether it is DONE, FAILED.
    commanded_position: the tool-point position (m, read-only) the last motion step
      asked for; it stays at the end of the last segment through dwells and grips.
    commanded_values: the same as a list of three floats.
    failure_reason: why the machine entered FAILED ('kind: detail'), else None.
    grasp: the grasp strategy of the object being picked or carried.
  """

  def __init__(self, params, control_timestep, plan=None):
    self.params = params
    self.plan = plans.pick_and_place() if plan is None else plan
    self._dt = control_timestep
    self._grip_steps = timing.grip_steps(params, control_timestep)
    self._hold_timeout_steps = motion.steps_of(grasp_lib.GRASPS[params.grasp].hold_timeout,
                                               control_timestep)
    self._stages = []
    self._strategies = []  # one a pick, in order
    for primitive in self.plan:
      strategy = None
      if isinstance(primitive, plans.Pick):
        strategy = grasp_lib.make(params.grasp, primitive.object)
        self._strategies.append(strategy)
      self._stages += [_Stage(state, primitive,
                              timing.state_steps(state, primitive, params, control_timestep),
                              strategy) for state in primitive.states]
    self._stages.append(_Stage(DONE, None, 0, None))
    self._first_grasp = (self._strategies[0] if self._strategies
                         else grasp_lib.make(params.grasp))
    self._steppers = {state: self._step_motion for state in MOTIONS}
    self._steppers.update({state: self._step_timed for state in _TIMED})
    self._steppers.update({GRASP: self._step_grasp, RELEASE: self._step_release,
                           DONE: self._step_hold, FAILED: self._step_hold})
    self._closing = self._opening = ()
    self._clear()

  def reset(self, physics, open_width):
    """Starts a new episode from the current physics state, the fingers open at `open_width` (m)."""
    self._clear()
    self._gripper = open_width
    # The grip's openings, by control step into GRASP (its last repeated while it waits for
    # a hold) and into RELEASE.
    grip = self._grip_steps
    self._closing = [open_width * (1.0 - trajectory.smoothstep(k / grip))
                     for k in range(grip + 1)]
    self._opening = [open_width * trajectory.smoothstep(k / grip) for k in range(grip + 1)]
    position = physics.end_effector_position()
    position.setflags(write=False)
    self.commanded_position = position
    self.commanded_values = position.tolist()
    for strategy in self._strategies:
      strategy.reset(physics)
    self._finger_axis = self.grasp.finger_axis(physics)

  def _clear(self):
    """Sets the per-episode state to that of an episode not yet begun."""
    self._index = 0
    self._enter(self._stages[0].state)
    self.visited = [self.state]
    self.failure_reason = None
    self.commanded_position = self.commanded_values = None
    self._commanded_values = None  # of the current motion's steps, as lists
    self._gripper = None  # m, the fingers' target: the open width from `reset` on
    self._watching = False  # whether a held object may be lost: from its grasp to its RELEASE
    self._grasp_offset = None
    self._grasp_heights = None
    self._finger_axis = None
    self.grasp = self._first_grasp

  def _enter(self, state):
    """Makes `state` the current one, with nothing of it run yet."""
    self.state = state
    self.moving = state in MOTIONS
    self.done = state == DONE
    self.failed = state == FAILED
    if self.failed:
      self._watching = False
    self._step_stage = self._steppers[state]
    self._commands = None  # a motion's, one a step, made at its first step
    self._hold = None  # the command that holds still, made at its first use
    self._counter = 0

  @property
  def finger_axis(self):
    """The world direction the fingers are kept along, or None."""
    return self._finger_axis

  def step(self, physics):
    """Advances the machine by one control step and returns the `Command` for it."""
    command = self._step_stage(physics)
    if self._watching:
      lost = self.grasp.lost(physics)
      if lost is not None:
        self._fail(self._never_lifted(physics) or f'{lost} in {self.state}')
    return command

  def _step_hold(self, physics):
    """Returns the command that holds the arm and the gripper where they are."""
    del physics
    if self._hold is None:
      self._hold = Command(self.commanded_position, False, None, 0, self._finger_axis,
                           self._gripper, False, False, self.grasp.object_name)
    return self._hold

  def _step_motion(self, physics):
    """Commands the next point of the motion's segment; ends the motion at its last."""
    commands = self._commands
    if commands is None:
      commands = self._commands = self._motion_commands(physics)
    command = commands[self._counter]
    self.commanded_values = self._commanded_values[self._counter]
    self._counter += 1
    self.commanded_position = command.position
    if self._counter == len(commands) and (self.state != LIFT
                                           or self._object_came_along(physics)):
      self._advance(physics)
    return command

  def _motion_commands(self, physics):
    """Returns the commands of every step of the current motion, from the tool point now to
    its `geometry.motion_target`: one that moves nothing for a segment too short to travel."""
    stage = self._stages[self._index]
    start = physics.end_effector_position()
    target = geometry.motion_target(stage.state, stage.primitive, self.params, physics, start,
                                    self._grasp_offset)
    segment = timing.segment(start, target, self.params, self._dt)
    axis, gripper, name = self._finger_axis, self._gripper, self.grasp.object_name
    if segment.travelled:
      self._commanded_values = [self.commanded_values]
      return [Command(self.commanded_position, False, segment, segment.n_steps, axis, gripper,
                      False, False, name)]
    positions = segment.positions()[1:]
    self._commanded_values = positions.tolist()
    make = tuple.__new__  # Command's own __new__, without its Python-level argument handling
    return [make(Command, (position, True, segment, step, axis, gripper, False, False, name))
            for step, position in enumerate(positions, start=1)]

  def _step_timed(self, physics):
    """Counts a step of a dwell or a wait; ends it at its time or its condition."""
    self._counter += 1
    stage = self._stages[self._index]
    if stage.state == WAIT and stage.primitive.until is not None:
      self._wait_for(physics, stage)
    elif self._counter >= stage.steps:
      self._advance(physics)
    return self._step_hold(physics)

  def _wait_for(self, physics, stage):
    """Ends a conditional wait once its condition holds; fails it once its time is up."""
    primitive = stage.primitive
    speed = physics.object_speed(primitive.object)
    if speed < plans.AT_REST_SPEED:  # 'at_rest', the one condition
      self._advance(physics)
    elif self._counter >= stage.steps:
      self._fail(failures.reason(
          failures.WAIT_TIMEOUT, f'{primitive!r} did not end within {primitive.seconds:g} s'
                                 f' (the object moves at {speed:.3f} m/s)'))

  def _step_grasp(self, physics):
    """Closes the gripper; welds on the step the grasp holds.

    The grasp holds once the fingers have closed for grip_time and the strategy
    says they hold; it fails if they do not within the strategy's hold timeout.
    """
    self._counter += 1
    counter = self._counter
    self._gripper = self._closing[min(counter, self._grip_steps)]
    self._hold = None
    holding = self.grasp.holding(physics, self._dt)
    if counter < self._grip_steps:
      return self._step_hold(physics)
    if not holding:
      if counter >= self._grip_steps + self._hold_timeout_steps:
        self._fail(f'{self.grasp.missed(physics)} after {counter * self._dt:.2f} s')
      return self._step_hold(physics)
    name = self.grasp.object_name
    self._grasp_offset = physics.end_effector_position() - physics.object_position(name)
    self._grasp_heights = (physics.end_effector_position()[2],
                           physics.object_position(name)[2])
    self._watching = self.grasp.can_lose
    self._advance(physics)
    return self._step_hold(physics)._replace(activate_weld=self.grasp.welds)

  def _step_release(self, physics):
    """Opens the gripper, switching a weld off at the first step."""
    release = self._counter == 0 and self.grasp.welds
    self._counter += 1
    self._gripper = self._opening[self._counter]
    self._hold = None
    if self._counter >= self._grip_steps:
      self._advance(physics)
    command = self._step_hold(physics)
    return command._replace(release_weld=True) if release else command

  def _rises(self, physics):
    """Returns how far (m) the tool point and the held object have risen since the grasp."""
    return (physics.end_effector_position()[2] - self._grasp_heights[0],
            physics.object_position(self.grasp.object_name)[2] - self._grasp_heights[1])

  def _object_came_along(self, physics):
    """At the end of LIFT: True if the object rose with the gripper, else fails."""
    reason = lift_shortfall(*self._rises(physics), LIFT)
    if reason is not None:
      self._fail(reason)
    return reason is None

  def _never_lifted(self, physics):
    """Returns the not_lifted reason if the object lost from the grasp never rose with the
    gripper (it stayed on the floor: too heavy, too slippery), else None."""
    tool_rise, object_rise = self._rises(physics)
    if tool_rise <= 0.0:
      return None
    return lift_shortfall(tool_rise, object_rise, f'{self.state} before it left the grasp')

  def _fail(self, reason):
    self.failure_reason = reason
    self._enter(FAILED)
    self.visited.append(FAILED)

  def _advance(self, physics):
    """Enters the next stage, skipping dwells and waits of no steps."""
    self._index += 1
    stage = self._stages[self._index]
    state = stage.state
    self._enter(state)
    self.visited.append(state)
    if state == RELEASE:
      self._watching = False
    elif state == APPROACH and stage.grasp is not self.grasp:
      self.grasp = stage.grasp  # a later pick's: the fingers turn for its object
      self._finger_axis = self.grasp.finger_axis(physics)
    if state in _TIMED and stage.steps == 0:
      self._advance(physics)  # a conditional wait has time: its seconds are above 0


def lift_shortfall(tool_rise, object_rise, where):
  """Returns the not_lifted reason of an object that rose `object_rise` (m) while the tool
  rose `tool_rise` (m) `where` (a state, said in the reason), if that is less than
  LIFT_FOLLOW_FRACTION of the tool's rise; else None."""
  if object_rise >= LIFT_FOLLOW_FRACTION * tool_rise:
    return None
  return failures.reason(
      failures.NOT_LIFTED, f'the object {"rose" if object_rise >= 0 else "sank"}'
                           f' {abs(object_rise) * 1000:.1f} mm while the gripper rose'
                           f' {tool_rise * 1000:.1f} mm in {where}')
