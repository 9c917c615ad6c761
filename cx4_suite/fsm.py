"""The chapter's pick-and-place state machine: what to do next, and where to move.

Fourteen states: seven motions (APPROACH, DESCEND, LIFT, MOVE, PLACE) and gripper
actions (GRASP, RELEASE), six dwells (DWELL_A .. DWELL_F) between them, and DONE.
Each motion is a straight Cartesian segment timed by a trapezoidal velocity
profile and followed through damped-least-squares IK once per control step; a
dwell keeps the last commanded joint targets; the gripper closes and opens along
a smoothstep. The weld grasp switches on at the end of GRASP and off at the
start of RELEASE.

The machine reads the physics and returns a `Command`; it writes nothing, so it
serves as the scripted task's controller and as an expert policy alike.
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from cx4_suite import errors
from cx4_suite import ik
from cx4_suite import trajectory
from cx4_suite import validation

CONTROL_TIMESTEP = 0.02  # s
MIN_SEGMENT = 1e-5  # m: a shorter segment is treated as already travelled

APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT = (
    'APPROACH', 'DWELL_A', 'DESCEND', 'DWELL_B', 'GRASP', 'DWELL_C', 'LIFT')
DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE = (
    'DWELL_D', 'MOVE', 'DWELL_E', 'PLACE', 'DWELL_F', 'RELEASE', 'DONE')
STATES = (APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT,
          DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE)
FAILED = 'FAILED'  # a grasp that did not hold or an object that was lost; see failure_reason
STATE_INDEX = {name: i for i, name in enumerate(STATES + (FAILED,))}
GRASPS = ('weld', 'friction')

HOLD_TIMEOUT = 0.5  # s a friction GRASP may wait, after closing, for the fingers to hold
STALL_SPEED = 1e-3  # m/s: fingers slower than this have stalled
MIN_HOLD_OPENING = 5e-4  # m: fingers stalled wider than this are blocked by the object
LIFT_FOLLOW_FRACTION = 0.5  # of the gripper's rise the object must share by the end of LIFT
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
  """Parameters of the scripted pick-and-place; defaults are the chapter's (21.5)."""
  v_max: float = 0.07  # m/s, cruise speed of every motion
  a_max: float = 0.9  # m/s^2
  approach_height: float = 0.055  # m, tool point above the object centre after APPROACH
  grasp_height: float = 0.015  # m, tool point above the object centre when grasping
  lift_height: float = 0.12  # m, straight up after the grasp
  carry_height: float = 0.12  # m, tool point above the goal at the end of MOVE
  dwell: float = 0.5  # s, length of each dwell
  grip_time: float = 0.6  # s, to close or open the gripper
  open_width: float = 0.012  # m, finger opening before the grasp and after release
  tool_axis: tuple = (0.0, 0.0, -1.0)  # world direction of the tool; None: position-only IK
  grasp: str = 'weld'  # 'weld' (the chapter's) or 'friction': the fingers squeeze the object

  def __post_init__(self):
    validation.positive('v_max', self.v_max, 2.0)
    validation.positive('a_max', self.a_max, 50.0)
    validation.number_in_range('approach_height', self.approach_height, 0.0, 0.5, True)
    validation.number_in_range('grasp_height', self.grasp_height, -0.1, 0.2, True)
    validation.number_in_range('lift_height', self.lift_height, 0.0, 0.5)
    validation.number_in_range('carry_height', self.carry_height, 0.0, 0.5)
    validation.number_in_range('dwell', self.dwell, 0.0, 10.0, True)
    validation.positive('grip_time', self.grip_time, 10.0)
    validation.positive('open_width', self.open_width)
    validation.choice('grasp', self.grasp, GRASPS)
    if self.grasp == 'friction' and self.tool_axis is None:
      raise errors.InvalidParameterError('a friction grasp needs a tool_axis, got None')
    if self.tool_axis is not None:
      axis = validation.vector('tool_axis', self.tool_axis, 3)
      if np.linalg.norm(axis) < 1e-9:
        raise errors.InvalidParameterError(f'tool_axis must be non-zero, got {self.tool_axis!r}')

  def steps(self, seconds):
    """Returns the number of control steps that `seconds` last (at least 1)."""
    return max(int(round(seconds / CONTROL_TIMESTEP)), 1)


class Command(NamedTuple):
  """What the machine asks of the arm for the next control step."""
  arm_targets: np.ndarray  # rad, the six servo targets
  gripper_opening: float  # m, target of both fingers
  activate_weld: bool  # switch the grasp weld on now, in the current relative pose
  release_weld: bool  # switch the grasp weld off now


class _Segment:
  """One straight Cartesian motion: start, end and its trapezoidal timing."""

  def __init__(self, start, end, v_max, a_max):
    self.start = start
    self.delta = end - start
    self.profile = trajectory.trapezoid_profile(float(np.linalg.norm(self.delta)), v_max, a_max)
    self.n_steps = max(math.ceil(self.profile.duration / CONTROL_TIMESTEP), 1)

  def position(self, step):
    """Returns the commanded position `step` control steps (1-based) into the motion."""
    t = min(step * CONTROL_TIMESTEP, self.profile.duration)
    fraction = trajectory.trapezoid_sample(self.profile, t)[0]
    return self.start + fraction * self.delta


class PickPlaceMachine:
  """Runs the fourteen states, one `step` per control step.

  Attributes:
    state: the current state's name.
    visited: the states entered so far, in order.
    commanded_position: the tool-point position (m) the last motion step asked
      for; it stays at the end of the last segment through dwells and grips.
    ik_failures: motion steps whose IK did not converge.
    worst_ik_error: the largest remaining IK position error (m).
    failure_reason: why the machine entered FAILED, else None.
  """

  def __init__(self, params, ik_solver):
    self.params = params
    self._ik = ik.TrackingSolver(ik_solver, predict=params.tool_axis is not None)
    self._dwell_steps = params.steps(params.dwell) if params.dwell > 0 else 0
    self._grip_steps = params.steps(params.grip_time)
    self._hold_timeout_steps = params.steps(HOLD_TIMEOUT)
    self._friction = params.grasp == 'friction'
    self._clear()

  def reset(self, physics):
    """Starts a new episode from the current physics state."""
    self._clear()
    self.commanded_position = physics.end_effector_position()
    self._ik.reset(physics.arm_joint_positions())
    self._finger_axis = _face_direction(physics) if self._friction else None

  def _clear(self):
    """Sets the per-episode state to that of an episode not yet begun."""
    self.state = APPROACH
    self.visited = [APPROACH]
    self.ik_failures = 0
    self.worst_ik_error = 0.0
    self.failure_reason = None
    self.commanded_position = None
    self._gripper = self.params.open_width
    self._segment = None
    self._counter = 0
    self._grasp_offset = None
    self._grasp_heights = None
    self._finger_axis = None
    self._last_opening = None

  @property
  def done(self):
    return self.state == DONE

  @property
  def failed(self):
    return self.state == FAILED

  def step(self, physics):
    """Advances the machine by one control step and returns the `Command` for it."""
    activate = release = False
    state = self.state
    if state in _AFTER_MOTION:
      if self._segment is None:
        self._start_segment(physics, self._motion_target(physics, state))
      if self._follow_segment() and (state != LIFT or self._object_came_along(physics)):
        self._enter(_AFTER_MOTION[state])
    elif state in _AFTER_DWELL:
      self._counter += 1
      if self._counter >= self._dwell_steps:
        self._enter(_AFTER_DWELL[state])
    elif state == GRASP:
      activate = self._grasp(physics)
    elif state == RELEASE:
      release = self._counter == 0
      self._counter += 1
      fraction = self._counter / self._grip_steps
      self._gripper = self.params.open_width * trajectory.smoothstep(fraction)
      if fraction >= 1.0:
        self._enter(DONE)
    if self.state in _CARRYING:
      self._check_carrying(physics)
    return Command(self._ik.joints.copy(), self._gripper, activate, release)

  def _grasp(self, physics):
    """Closes the gripper; returns True on the step the weld should switch on.

    A weld grasp closes for grip_time and welds. A friction grasp closes for
    grip_time, then waits until the fingers hold: both pads touch the object, or
    the fingers stalled short of closing. It fails after HOLD_TIMEOUT without.
    """
    self._counter += 1
    fraction = min(self._counter / self._grip_steps, 1.0)
    self._gripper = self.params.open_width * (1.0 - trajectory.smoothstep(fraction))
    opening = physics.finger_opening()
    stalled = (self._last_opening is not None and abs(opening - self._last_opening)
               < STALL_SPEED * CONTROL_TIMESTEP)
    self._last_opening = opening
    if fraction < 1.0:
      return False
    if self._friction:
      left, right = physics.finger_contacts()
      if not ((left and right) or (stalled and opening > MIN_HOLD_OPENING)):
        if self._counter >= self._grip_steps + self._hold_timeout_steps:
          self._fail(f'GRASP: the fingers do not hold the object after'
                     f' {self._counter * CONTROL_TIMESTEP:.2f} s (opening'
                     f' {opening * 1000:.1f} mm, contact left {left}, right {right})')
        return False
    self._grasp_offset = physics.end_effector_position() - physics.object_position()
    self._grasp_heights = (physics.end_effector_position()[2], physics.object_position()[2])
    self._enter(DWELL_C)
    return not self._friction

  def _object_came_along(self, physics):
    """At the end of LIFT: True if the object rose with the gripper, else fails."""
    tool_rise = physics.end_effector_position()[2] - self._grasp_heights[0]
    object_rise = physics.object_position()[2] - self._grasp_heights[1]
    if object_rise >= LIFT_FOLLOW_FRACTION * tool_rise:
      return True
    self._fail(f'LIFT: the object rose {object_rise * 1000:.1f} mm of the gripper\'s'
               f' {tool_rise * 1000:.1f} mm')
    return False

  def _check_carrying(self, physics):
    """Fails a friction episode if the object left the grasp."""
    if self._friction and not physics.object_between_fingers():
      self._fail(f'{self.state}: the object left the grasp at'
                 f' {np.round(physics.object_position(), 4).tolist()} m')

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
    up = np.array([0.0, 0.0, 1.0])
    if state == APPROACH:
      return physics.object_position() + p.approach_height * up
    if state == DESCEND:
      return physics.object_position() + p.grasp_height * up
    if state == LIFT:
      return physics.end_effector_position() + p.lift_height * up
    if state == MOVE:
      return physics.goal_position() + p.carry_height * up
    # PLACE: lower the object until its bottom face reaches the goal's height.
    object_half = physics.object_half_size()
    return physics.goal_position() + object_half * up + self._grasp_offset

  def _start_segment(self, physics, target):
    self._segment = _Segment(physics.end_effector_position(), target,
                             self.params.v_max, self.params.a_max)
    self._ik.settle()
    self._counter = 0
    if self._segment.profile.distance < MIN_SEGMENT:
      self._counter = self._segment.n_steps

  def _follow_segment(self):
    """Commands the next point of the current segment; returns True when it is finished."""
    segment = self._segment
    if self._counter < segment.n_steps:
      self._counter += 1
      self.commanded_position = segment.position(self._counter)
      result = self._ik.solve(self.commanded_position, self.params.tool_axis, self._finger_axis)
      if not result.converged:
        self.ik_failures += 1
      self.worst_ik_error = max(self.worst_ik_error, result.position_error)
    return self._counter >= segment.n_steps


def waypoints(params, physics):
  """Returns the motion end points (state, tool position) of an episode from this scene.

  The grasp offset is taken as `grasp_height` straight up, as planned; the machine
  itself uses the offset measured when the weld closes.
  """
  up = np.array([0.0, 0.0, 1.0])
  obj, goal = physics.object_position(), physics.goal_position()
  grasp = obj + params.grasp_height * up
  return [(APPROACH, obj + params.approach_height * up),
          (DESCEND, grasp),
          (LIFT, grasp + params.lift_height * up),
          (MOVE, goal + params.carry_height * up),
          (PLACE, goal + (physics.object_half_size() + params.grasp_height) * up)]


def _face_direction(physics):
  """Returns the object's horizontal face normal closest to the current finger axis.

  Squeezing along it puts the finger pads flat on two opposite faces of the cube.
  """
  finger = physics.finger_axis()
  rotation = physics.object_rotation()
  candidates = [sign * rotation[:, i] for i in (0, 1) for sign in (1.0, -1.0)]
  best = max(candidates, key=lambda axis: float(np.dot(axis, finger)))
  best = best - np.dot(best, [0.0, 0.0, 1.0]) * np.array([0.0, 0.0, 1.0])
  return best / np.linalg.norm(best)
