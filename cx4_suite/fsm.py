"""The chapter's pick-and-place state machine: what to do next, and where to move.

Fourteen states: seven motions and gripper actions (APPROACH, DESCEND, GRASP,
LIFT, MOVE, PLACE, RELEASE), six dwells (DWELL_A .. DWELL_F) between them, and
DONE; FAILED ends an episode whose grasp did not hold or whose object was lost.
Each motion is a straight Cartesian `motion.Segment` timed by a profile of
`trajectory.PROFILES` (the chapter's trapezoid by default); a dwell holds the
last joint targets; the gripper closes and opens along a smoothstep. How the
object is held (the chapter's weld, or friction) is a strategy of
`cx4_suite.grasp`.

The machine reads the physics and returns a Cartesian `Command` each control
step; it writes nothing. `IkFollower` turns commands into joint targets, so the
machine serves the scripted tasks, and as an expert policy, agents acting in
joint space or in Cartesian steps alike.
"""

import dataclasses
from typing import NamedTuple, Optional

import numpy as np

from cx4_suite import errors
from cx4_suite import grasp as grasp_lib
from cx4_suite import ik
from cx4_suite import motion
from cx4_suite import trajectory
from cx4_suite import validation

APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT = (
    'APPROACH', 'DWELL_A', 'DESCEND', 'DWELL_B', 'GRASP', 'DWELL_C', 'LIFT')
DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE = (
    'DWELL_D', 'MOVE', 'DWELL_E', 'PLACE', 'DWELL_F', 'RELEASE', 'DONE')
STATES = (APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT,
          DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE)
FAILED = 'FAILED'  # a grasp that did not hold or an object that was lost; see failure_reason
STATE_INDEX = {name: i for i, name in enumerate(STATES + (FAILED,))}
MOTIONS = (APPROACH, DESCEND, LIFT, MOVE, PLACE)

LIFT_FOLLOW_FRACTION = 0.5  # of the gripper's rise the object must share by the end of LIFT
KNOT_SPACING = 0.01  # m between the IK knots of a motion (see IkFollower)
UP = np.array([0.0, 0.0, 1.0])
# While the object is carried, the states in which it must stay in the grasp.
_CARRYING = (DWELL_C, LIFT, DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F)
# Each dwell, and the state that follows it.
_AFTER_DWELL = {DWELL_A: DESCEND, DWELL_B: GRASP, DWELL_C: LIFT, DWELL_D: MOVE,
                DWELL_E: PLACE, DWELL_F: RELEASE}
# Each motion, and the dwell that follows it.
_AFTER_MOTION = {APPROACH: DWELL_A, DESCEND: DWELL_B, LIFT: DWELL_D, MOVE: DWELL_E,
                 PLACE: DWELL_F}


@dataclasses.dataclass(frozen=True)
class PickPlaceParams:
  """Parameters of the scripted pick-and-place; defaults are the chapter's (21.5).

  Durations are checked against the control step by the tasks, which know it.
  """
  profile: str = 'trapezoid'  # of every motion, a name of trajectory.PROFILES
  v_max: float = 0.07  # m/s, cruise speed of every motion
  a_max: float = 0.9  # m/s^2
  j_max: float = motion.J_MAX  # m/s^3, for the profiles that limit jerk
  approach_height: float = 0.055  # m, tool point above the object centre after APPROACH
  grasp_height: float = 0.015  # m, tool point above the object centre when grasping
  lift_height: float = 0.12  # m, straight up after the grasp
  carry_height: float = 0.12  # m, tool point above the goal at the end of MOVE
  dwell: float = 0.5  # s, length of each dwell
  grip_time: float = 0.6  # s, to close or open the gripper
  tool_axis: Optional[tuple] = (0.0, 0.0, -1.0)  # world direction of the tool; None: any
  grasp: str = 'weld'  # 'weld' (the chapter's) or 'friction': the fingers squeeze the object

  def __post_init__(self):
    motion.check_profile(self.profile)
    motion.check_limits(self.v_max, self.a_max, self.j_max)
    validation.number_in_range('approach_height', self.approach_height, 0.0, 0.5, True)
    validation.number_in_range('grasp_height', self.grasp_height, -0.1, 0.2, True)
    validation.number_in_range('lift_height', self.lift_height, 0.0, 0.5)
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
  new_segment: bool  # the first step of a motion: forget the predicted joint motion
  segment: Optional[motion.Segment]  # the motion being followed, or None
  step: int  # control steps into `segment` (1 on its first)
  finger_axis: Optional[np.ndarray]  # world direction for the fingers to separate along
  gripper_opening: float  # m, target of both fingers
  activate_weld: bool  # switch the grasp weld on now, in the current relative pose
  release_weld: bool  # switch the grasp weld off now


class PickPlaceMachine:
  """Runs the fourteen states, one `step` per control step.

  Attributes:
    state: the current state's name.
    visited: the states entered so far, in order.
    commanded_position: the tool-point position (m) the last motion step asked
      for; it stays at the end of the last segment through dwells and grips.
    failure_reason: why the machine entered FAILED ('kind: detail'), else None.
  """

  def __init__(self, params, control_timestep):
    self.params = params
    self.grasp = grasp_lib.make(params.grasp)
    self._dt = control_timestep
    self._dwell_steps = motion.steps_of(params.dwell, control_timestep)
    self._grip_steps = max(motion.steps_of(params.grip_time, control_timestep), 1)
    self._hold_timeout_steps = motion.steps_of(self.grasp.hold_timeout, control_timestep)
    self._open_width = 0.0
    self._clear()

  def reset(self, physics, open_width):
    """Starts a new episode from the current physics state, the fingers open at `open_width` (m)."""
    self._clear()
    self._open_width = open_width
    self._gripper = open_width
    self.commanded_position = physics.end_effector_position()
    self.grasp.reset(physics)
    self._finger_axis = self.grasp.finger_axis(physics)

  def _clear(self):
    """Sets the per-episode state to that of an episode not yet begun."""
    self.state = APPROACH
    self.visited = [APPROACH]
    self.failure_reason = None
    self.commanded_position = None
    self._gripper = self._open_width
    self._segment = None
    self._counter = 0
    self._grasp_offset = None
    self._grasp_heights = None
    self._finger_axis = None

  @property
  def done(self):
    return self.state == DONE

  @property
  def failed(self):
    return self.state == FAILED

  @property
  def moving(self):
    """Whether the machine is in one of the motion states."""
    return self.state in _AFTER_MOTION

  @property
  def finger_axis(self):
    """The world direction the fingers are kept along this episode, or None."""
    return self._finger_axis

  def step(self, physics):
    """Advances the machine by one control step and returns the `Command` for it."""
    activate = release = solve = new_segment = False
    segment, step = None, 0
    state = self.state
    if state in _AFTER_MOTION:
      if self._segment is None:
        self._start_segment(physics, self._motion_target(physics, state))
        new_segment = True
      segment = self._segment
      solve = self._counter < segment.n_steps
      finished = self._follow_segment()
      step = self._counter
      if finished and (state != LIFT or self._object_came_along(physics)):
        self._enter(_AFTER_MOTION[state])
    elif state in _AFTER_DWELL:
      self._counter += 1
      if self._counter >= self._dwell_steps:
        self._enter(_AFTER_DWELL[state])
    elif state == GRASP:
      activate = self._grasp(physics)
    elif state == RELEASE:
      release = self._counter == 0 and self.grasp.welds
      self._counter += 1
      fraction = self._counter / self._grip_steps
      self._gripper = self._open_width * trajectory.smoothstep(fraction)
      if fraction >= 1.0:
        self._enter(DONE)
    if self.state in _CARRYING:
      lost = self.grasp.lost(physics)
      if lost is not None:
        self._fail(self._never_lifted(physics) or f'{lost} in {self.state}')
    return Command(self.commanded_position, solve, new_segment, segment, step,
                   self._finger_axis, self._gripper, activate, release)

  def _grasp(self, physics):
    """Closes the gripper; returns True on the step the weld should switch on.

    The grasp holds once the fingers have closed for grip_time and the strategy
    says they hold; it fails if they do not within the strategy's hold timeout.
    """
    self._counter += 1
    fraction = min(self._counter / self._grip_steps, 1.0)
    self._gripper = self._open_width * (1.0 - trajectory.smoothstep(fraction))
    holding = self.grasp.holding(physics, self._dt)
    if fraction < 1.0:
      return False
    if not holding:
      if self._counter >= self._grip_steps + self._hold_timeout_steps:
        self._fail(f'{self.grasp.missed(physics)} after {self._counter * self._dt:.2f} s')
      return False
    self._grasp_offset = physics.end_effector_position() - physics.object_position()
    self._grasp_heights = (physics.end_effector_position()[2], physics.object_position()[2])
    self._enter(DWELL_C)
    return self.grasp.welds

  def _object_came_along(self, physics):
    """At the end of LIFT: True if the object rose with the gripper, else fails."""
    tool_rise = physics.end_effector_position()[2] - self._grasp_heights[0]
    object_rise = physics.object_position()[2] - self._grasp_heights[1]
    if object_rise >= LIFT_FOLLOW_FRACTION * tool_rise:
      return True
    self._fail(f'not_lifted: the object rose {object_rise * 1000:.1f} mm of the gripper\'s'
               f' {tool_rise * 1000:.1f} mm in LIFT')
    return False

  def _never_lifted(self, physics):
    """Returns the not_lifted reason if the object lost from the grasp never rose with the
    gripper (it stayed on the floor: too heavy, too slippery), else None."""
    tool_rise = physics.end_effector_position()[2] - self._grasp_heights[0]
    object_rise = physics.object_position()[2] - self._grasp_heights[1]
    if tool_rise <= 0.0 or object_rise >= LIFT_FOLLOW_FRACTION * tool_rise:
      return None
    return (f'not_lifted: the object rose {object_rise * 1000:.1f} mm of the gripper\'s'
            f' {tool_rise * 1000:.1f} mm in {self.state} before it left the grasp')

  def _fail(self, reason):
    self.failure_reason = reason
    self._segment = None
    self.state = FAILED
    self.visited.append(FAILED)

  def _enter(self, state):
    self.state = state
    self.visited.append(state)
    self._segment = None
    self._counter = 0
    if state in _AFTER_DWELL and self._dwell_steps == 0:
      self._enter(_AFTER_DWELL[state])

  def _motion_target(self, physics, state):
    """Returns where the tool point should be at the end of motion `state`."""
    p = self.params
    if state == APPROACH:
      return physics.object_position() + p.approach_height * UP
    if state == DESCEND:
      return physics.object_position() + p.grasp_height * UP
    if state == LIFT:
      return physics.end_effector_position() + p.lift_height * UP
    if state == MOVE:
      return physics.goal_position() + p.carry_height * UP
    # PLACE: lower the object until its bottom face reaches the goal's height.
    object_half = physics.object_half_size()
    return physics.goal_position() + object_half * UP + self._grasp_offset

  def _start_segment(self, physics, target):
    start = physics.end_effector_position()
    self._segment = motion.Segment(start, target - start, self.params.profile,
                                   self.params.limits, self._dt)
    self._counter = self._segment.n_steps if self._segment.travelled else 0

  def _follow_segment(self):
    """Commands the next point of the current segment; returns True when it is finished."""
    segment = self._segment
    if self._counter < segment.n_steps:
      self._counter += 1
      self.commanded_position = segment.position(self._counter)
    return self._counter >= segment.n_steps


class IkFollower:
  """Turns the machine's commands into the arm's joint targets through DLS IK.

  Along a motion, IK is solved at knots no more than `knot_spacing` apart on the
  segment, one knot ahead, and the joint targets of the steps in between are
  interpolated linearly in the segment's fraction between the knots' solutions:
  the tool point then leaves the straight line by the chord error of the joint
  path, which benchmarks/run_benchmarks.py measures. Every knot lands exactly,
  the segment's end included. Each knot's solve starts from a prediction: with
  the tool axis kept, the joints extrapolated along the last knots; for
  position only, the last knot's solution moved by the last Jacobian's damped
  pseudo-inverse of the knot's displacement (extrapolating the joints would
  repeat the null-space pull). With `knot_spacing` None every step is solved,
  from the last solution plus its change.

  Attributes:
    joints: the current joint targets (rad).
    ik_failures: solves that did not converge.
    worst_ik_error: the largest remaining IK position error (m).
  """

  def __init__(self, solver, tool_axis, knot_spacing=KNOT_SPACING):
    """Args: solver, an `ik.DlsIkSolver` of the arm; tool_axis, the world tool direction
    every solve keeps (None: position only); knot_spacing, m between knots, or None."""
    self._tool_axis = tool_axis
    self._spacing = knot_spacing
    self._predict = tool_axis is not None
    self._tracker = ik.TrackingSolver(solver, predict=self._predict)
    self._solver = solver
    self.joints = np.zeros(solver.n_joints)
    self._behind = np.zeros(solver.n_joints)  # the joints at the knot behind
    self._span = np.zeros(solver.n_joints)  # the knot ahead's joints less the one behind's
    self._slope = np.zeros(solver.n_joints)  # of the joints in the fraction, between the last two
    self._guess = np.zeros(solver.n_joints)
    self._knot_step = np.zeros(solver.n_joints)  # the position-only prediction's joint change
    self._segment = None
    self._knot = 0
    self._fractions = (0.0, 0.0)  # of the knots behind and ahead
    self._previous_fraction = None  # of the knot before the one behind, once there is one
    self.ik_failures = 0
    self.worst_ik_error = 0.0

  def reset(self, joints):
    """Starts an episode at `joints` (rad), as if none had run before."""
    self._tracker.reset(joints)
    self._solver.forget()
    np.copyto(self.joints, joints)
    self._segment = None
    self.ik_failures = 0
    self.worst_ik_error = 0.0

  def follow(self, command):
    """Returns the joint targets (rad, a view kept up to date) for `command`."""
    if command.new_segment:
      self._tracker.settle()
      self._segment = None
    if command.solve:
      if self._spacing is None or command.segment is None:
        result = self._tracker.solve(command.position, self._tool_axis, command.finger_axis)
        self._count(result)
        np.copyto(self.joints, result.joint_positions)
      else:
        self._interpolate(command)
    return self.joints

  def _count(self, result):
    if not result.converged:
      self.ik_failures += 1
    if result.position_error > self.worst_ik_error:
      self.worst_ik_error = result.position_error

  def _interpolate(self, command):
    """Sets `joints` for the command's step of its segment, solving the next knot if due."""
    segment, step = command.segment, command.step
    if segment is not self._segment:
      self._segment, self._knot = segment, 0
      self._fractions = (0.0, 0.0)
      self._previous_fraction = None
      np.copyto(self._behind, self.joints)  # the segment starts from the current targets
      self._span[:] = 0.0
    if step > self._knot:
      self._next_knot(segment, step, command.finger_axis)
    behind, ahead = self._fractions
    weight = 1.0 if ahead == behind else (segment.fraction(step) - behind) / (ahead - behind)
    np.multiply(self._span, weight, out=self.joints)
    self.joints += self._behind

  def _next_knot(self, segment, step, finger_axis):
    """Solves the knot after `step`: it becomes the one ahead, the last one the one behind.

    With the tool axis kept, the solve starts from the joints extrapolated along
    the last knots: a quadratic in the fraction through the last three (a line
    through two); for position only, from the first-order step of the last Jacobian.
    """
    first, behind = self._fractions
    if self._knot:
      self._behind += self._span
    self._knot, ahead = segment.knot_after(step, behind, self._spacing)
    np.copyto(self._guess, self._behind)
    if not self._predict:
      self._solver.position_step((ahead - behind) * segment.delta, self._knot_step)
      self._guess += self._knot_step
    elif self._predict and behind > first:
      slope = self._span / (behind - first)
      self._guess += slope * (ahead - behind)
      if self._previous_fraction is not None:
        curvature = (slope - self._slope) / (behind - self._previous_fraction)
        self._guess += curvature * ((ahead - behind) * (ahead - first))
      np.copyto(self._slope, slope)
      self._previous_fraction = first
    position = segment.start + ahead * segment.delta
    result = self._solver.solve(self._guess, position, self._tool_axis, finger_axis)
    self._count(result)
    np.subtract(result.joint_positions, self._behind, out=self._span)
    self._fractions = (behind, ahead)


def waypoints(params, object_position, goal_position, object_half):
  """Returns the motion end points (state, tool position, m) of an episode through a scene.

  The grasp offset is taken as `grasp_height` straight up, as planned; the machine
  itself uses the offset measured when the grasp closes.
  """
  obj, goal = np.asarray(object_position, float), np.asarray(goal_position, float)
  grasp = obj + params.grasp_height * UP
  return [(APPROACH, obj + params.approach_height * UP),
          (DESCEND, grasp),
          (LIFT, grasp + params.lift_height * UP),
          (MOVE, goal + params.carry_height * UP),
          (PLACE, goal + (object_half + params.grasp_height) * UP)]


def planned_steps(params, start, points, control_timestep, settle_time=0.0):
  """Returns the control steps an episode takes from tool position `start` through `points`.

  Counts each segment's steps as the machine times them, the six dwells, the two
  grips and `settle_time` (s); a friction grasp's wait for the fingers to hold is
  not counted.
  """
  steps = 0
  previous = np.asarray(start, dtype=float)
  for _, point in points:
    steps += motion.Segment(previous, point - previous, params.profile, params.limits,
                            control_timestep).n_steps
    previous = point
  steps += 6 * motion.steps_of(params.dwell, control_timestep)
  steps += 2 * max(motion.steps_of(params.grip_time, control_timestep), 1)
  return steps + motion.steps_of(settle_time, control_timestep)
