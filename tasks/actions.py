"""How an agent acts: absolute joint targets, or Cartesian steps of the tool point.

Both modes take actions in [-1, 1] (float32 or float64; a value at a bound is
inside it, a value beyond is an error, never clipped):

`action='joint'`, 7 values: the six arm servo targets and the finger opening,
  each mapped linearly from [-1, 1] onto its actuator's control range
  (`target = low + (a + 1) / 2 * (high - low)`): -1 is the lower joint limit,
  +1 the upper; for the fingers -1 is closed and +1 the full travel.

`action='ee_delta'`, 5 values: a displacement of the tool point's reference,
  `a[0:3] * max_step` m (world x, y, z; `max_step`, the task's `action_scale`,
  MAX_STEP by default); a turn of the fingers' reference axis about the vertical,
  `a[3] * MAX_YAW` rad; and the finger opening as in joint mode. The reference
  starts at the tool point each episode and moves by the displacement every
  control step (by default at most 0.25 m/s along each axis, against the expert's
  0.15 m/s cruise); the observations carry both references
  (`reference_position`, `finger_reference`); damped-least-squares IK
  underneath turns it into servo targets that keep the tool axis pointing
  straight down and the fingers along the reference axis, as Fetch's and
  robosuite's operational-space controllers keep their grippers' orientation.
  The reference never leads the tool point by more than MAX_LEAD, nor the
  finger reference the fingers' own axis by more than MAX_YAW_LEAD: pushed
  farther (into the floor, out of reach, past the wrist's limit), each stays
  that far ahead, so neither winds up. The IK is differential (IK_METHOD): one
  damped-least-squares step a control step from the last step's joint targets
  towards the moved references, so the targets converge over steps, as an
  operational-space controller's do; references within the IK's tolerances of
  the last targets keep them. Its damping grows where a step made no progress
  (a reference out of reach), so the targets settle there instead of swinging.
"""

import math

import numpy as np
from dm_env import specs

from cx4_suite import ik
from cx4_suite import model
from cx4_suite.tasks import common

MODES = ('joint', 'ee_delta')
# The per-step limits fit the task's speeds: the expert's reference cruises at 0.15 m/s
# (3 mm a step, 60% of MAX_STEP); MAX_YAW turns the fingers 45 degrees in 26 steps.
MAX_STEP = 0.005  # m the tool point may be moved per control step along each axis (0.25 m/s)
MAX_STEP_RANGE = (0.001, 0.05)  # m: the step a task's `action_scale` may set, up to MAX_LEAD
MAX_YAW = 0.03  # rad the finger axis may be turned per control step (1.5 rad/s)
MAX_LEAD = 0.05  # m the reference may lead the tool point
# rad the finger reference may lead the fingers' own axis about the vertical (10 turns of
# MAX_YAW; the expert's leads at most 0.14 rad): held there, a reference turned past the
# wrist's limit cannot wind on until the IK flips the wrist.
MAX_YAW_LEAD = 0.3
# How ee_delta's IK turns the references into servo targets: 'differential', one damped
# step a control step (`ik.DifferentialSolver`), or 'converged', a solve to the IK's
# tolerances every step (`ik.TrackingSolver`; what ee_delta did before, kept for the
# benchmark and the tests to compare against).
IK_METHOD = 'differential'
IK_METHODS = ('differential', 'converged')
# A converged solve stops, not converged, once an iteration cuts no remaining error by
# 1%. An unreachable reference otherwise took all 300 iterations every step, which put a
# random policy's episode at 19x the cost of its physics.
IK_STALL_RATIO = 0.99
JOINT_NAMES = model.ARM_ACTUATORS + ('gripper_opening',)
EE_DELTA_NAMES = ('dx', 'dy', 'dz', 'dyaw', 'gripper_opening')


def _spec(names):
  size = len(names)
  return specs.BoundedArray((size,), np.float64, -np.ones(size), np.ones(size),
                            name='\t'.join(names))


def _observations(sizes, values):
  """Returns an action mode's observations, a new array each: `values` (floats) laid out by
  `sizes`, its (name, size) pairs in order."""
  observations, start = {}, 0
  for name, size in sizes:
    observations[name] = np.array(values[start:start + size])
    start += size
  return observations


def _to_range(action, low, high):
  """Maps action values in [-1, 1] onto [low, high]."""
  return low + (action + 1.0) * 0.5 * (high - low)


def _from_range(value, low, high):
  """Maps values in [low, high] onto [-1, 1] (the inverse of `_to_range`)."""
  return 2.0 * (value - low) / (high - low) - 1.0


class JointActions:
  """action='joint': the six arm servo targets and the finger opening, normalised."""

  mode = 'joint'

  def __init__(self, physics):
    ranges = physics.model.actuator_ctrlrange
    self._low = ranges[physics.arm_actuator_ids, 0].copy()
    self._high = ranges[physics.arm_actuator_ids, 1].copy()
    # `_to_range`'s (high - low) / 2, once: (a + 1) / 2 (high - low) = (a + 1) ((high - low)
    # / 2) bit for bit, halving being exact.
    self._half_span = 0.5 * (self._high - self._low)
    # The same bounds as floats, for the per-step writes.
    self._ranges = tuple(zip(self._half_span.tolist(), self._low.tolist()))
    self.travel = float(ranges[physics.finger_actuator_ids[0], 1])
    self.spec = _spec(JOINT_NAMES)
    self.check = common.ActionCheck(self.spec)

  def reset(self, physics):
    """Starts an episode."""
    del physics  # joint actions keep no state

  def observations(self):
    """Returns the action mode's own observations: none (joint actions keep no state)."""
    return _observations(self.observation_sizes, self.observation_values())

  observation_sizes = ()  # (name, size) of each of `observations`, in the order of its values

  def observation_values(self):
    """Returns the values of `observations` as floats, in the order of `observation_sizes`."""
    return ()

  def apply(self, action, physics):
    """Writes the servo targets of a checked `action` (`_to_range` of each value, as
    floats: (a + 1) ((high - low) / 2) + low, bit for bit `_to_range`'s, halving being
    exact) and both fingers' target in one assignment; returns the finger opening (m)."""
    *arm, grip = action.tolist()
    opening = _to_range(grip, 0.0, self.travel)
    targets = [(value + 1.0) * half + low for value, (half, low) in zip(arm, self._ranges)]
    targets += (opening, opening)
    physics.set_robot_targets(targets)
    return opening

  def action_for(self, joint_targets, opening):
    """Returns the action that asks for `joint_targets` (rad) and the finger `opening` (m),
    each kept within the spec."""
    action = np.empty(7)
    action[:6] = np.clip(_from_range(joint_targets, self._low, self._high), -1.0, 1.0)
    action[6] = _gripper_action(opening, self.travel)
    return action


class EndEffectorDeltaActions:
  """action='ee_delta': steps of a tool-point reference and turns of a finger-axis reference,
  through IK, the tool pointing down.

  Attributes:
    reference: the tool point's reference (m, three floats), where the IK puts it.
    finger_reference: the horizontal unit axis (three floats) the fingers are kept along.
    ik_method: one of IK_METHODS.
    solver: the IK, an `ik.DifferentialSolver` ('differential') or an `ik.TrackingSolver`
      ('converged').
  """

  mode = 'ee_delta'

  def __init__(self, physics, ik_method=None, max_step=MAX_STEP):
    """`ik_method`: one of IK_METHODS; None reads IK_METHOD. `max_step`: m the reference
    moves per control step along each axis at a full action."""
    self.max_step = max_step
    self.travel = float(physics.model.actuator_ctrlrange[physics.finger_actuator_ids[0], 1])
    self.spec = _spec(EE_DELTA_NAMES)
    self.check = common.ActionCheck(self.spec)
    self.ik_method = IK_METHOD if ik_method is None else ik_method
    if self.ik_method not in IK_METHODS:
      raise ValueError(f'ik_method must be one of {IK_METHODS}, got {self.ik_method!r}')
    if self.ik_method == 'differential':
      self.solver = ik.differential_arm_solver(physics)
    else:
      self.solver = ik.TrackingSolver(ik.arm_solver(physics, stall_ratio=IK_STALL_RATIO),
                                     predict=True)
    self.reference = [0.0, 0.0, 0.0]
    self.finger_reference = (1.0, 0.0, 0.0)
    self._unsolved = True

  def reset(self, physics):
    """Starts an episode: the references where the tool point and the fingers' axis are."""
    self.solver.reset(physics.arm_joint_positions())
    self.reference = physics.views.end_effector_position.tolist()
    self.finger_reference = _horizontal(physics.finger_axis())
    self._unsolved = True  # the first step solves, whatever its action

  def apply(self, action, physics):
    """Moves the references by a checked `action` and writes the servo targets; returns the
    finger opening (m)."""
    dx, dy, dz, turn, grip = action.tolist()
    rx, ry, rz = self.reference
    step = self.max_step
    rx, ry, rz = rx + dx * step, ry + dy * step, rz + dz * step
    tx, ty, tz = physics.views.end_effector_position.tolist()
    lx, ly, lz = rx - tx, ry - ty, rz - tz
    distance = math.sqrt(lx * lx + ly * ly + lz * lz)
    if distance > MAX_LEAD:
      shrink = MAX_LEAD / distance
      rx, ry, rz = tx + lx * shrink, ty + ly * shrink, tz + lz * shrink
    reference = [rx, ry, rz]
    fx, fy, fz = physics.views.finger_axis.tolist()
    finger = _led(_turned(self.finger_reference, turn * MAX_YAW), (fx, fy, fz))
    if self.ik_method == 'differential':
      self.reference, self.finger_reference = reference, finger
      physics.set_arm_targets(self.solver.step(reference, model.TOP_DOWN_AXIS, finger))
    elif reference != self.reference or finger != self.finger_reference or self._unsolved:
      self.reference, self.finger_reference = reference, finger
      result = self.solver.solve(reference, model.TOP_DOWN_AXIS, finger)
      self._unsolved = False
      physics.set_arm_targets(result.joint_positions)
    else:  # the same target as the last step's: its solution stands, and the motion stopped
      self.solver.settle()
    opening = (grip + 1.0) * 0.5 * self.travel
    physics.set_gripper_opening(opening)
    return opening

  def observations(self):
    """Returns the action mode's own observations, new arrays: the tool point's reference
    (m) and the fingers' reference axis (its horizontal x, y)."""
    return _observations(self.observation_sizes, self.observation_values())

  observation_sizes = (('finger_reference', 2), ('reference_position', 3))

  def observation_values(self):
    """Returns the values of `observations` as floats, in the order of `observation_sizes`."""
    x, y, _ = self.finger_reference
    return (x, y, *self.reference)

  def action_for(self, position, finger_axis, opening, reference, finger_reference):
    """Returns the action that moves the references, `reference` (m) and the horizontal
    `finger_reference` (x, y) as observed, towards `position` (m) and the horizontal
    `finger_axis` (x, y; None: not turned), and asks for the finger `opening` (m), each
    kept within the spec (a far reference is reached over several steps)."""
    cx, cy, cz = position
    rx, ry, rz = reference
    yaw = 0.0
    if finger_axis is not None:
      yaw = _yaw_between(finger_reference, finger_axis)
    step = self.max_step
    return np.array([_unit_clip((cx - rx) / step), _unit_clip((cy - ry) / step),
                     _unit_clip((cz - rz) / step), _unit_clip(yaw / MAX_YAW),
                     _gripper_action(opening, self.travel)])


ACTIONS = {mode.mode: mode for mode in (JointActions, EndEffectorDeltaActions)}


def make(mode, physics, **options):
  """Returns the action mode `mode` ('joint' or 'ee_delta') for `physics`, made with
  `options` (ee_delta's `max_step`)."""
  return ACTIONS[mode](physics, **options)


def _unit_clip(value):
  """`value` kept within [-1, 1]: the expert's actions stay within the spec."""
  return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value


def _gripper_action(opening, travel):
  return _unit_clip(_from_range(opening, 0.0, travel))


def _horizontal(direction):
  """Returns `direction` projected onto the horizontal plane, as a unit vector (three floats)."""
  x, y = float(direction[0]), float(direction[1])
  norm = math.hypot(x, y)
  return (x / norm, y / norm, 0.0)


def _turned(direction, angle):
  """Returns the horizontal `direction` turned by `angle` (rad) about the vertical."""
  if not angle:
    return direction
  cos, sin = math.cos(angle), math.sin(angle)
  x, y, _ = direction
  return (cos * x - sin * y, sin * x + cos * y, 0.0)


def _led(finger, axis):
  """Returns the horizontal finger reference `finger`, turned back to within MAX_YAW_LEAD of
  the fingers' own `axis` (projected onto the horizontal plane) if it led it farther."""
  ax, ay, _ = axis
  fx, fy, _ = finger
  angle = math.atan2(ax * fy - ay * fx, ax * fx + ay * fy)  # from the fingers' axis
  if -MAX_YAW_LEAD <= angle <= MAX_YAW_LEAD:
    return finger
  norm = math.hypot(ax, ay)
  return _turned((ax / norm, ay / norm, 0.0), math.copysign(MAX_YAW_LEAD, angle))


def _yaw_between(direction, target):
  """Returns the angle (rad, in [-pi, pi]) that turns `direction` onto `target` about the vertical.

  The fingers are symmetric: a target axis and its opposite grip alike, so the
  smaller of the two turns is returned.
  """
  angle = math.atan2(direction[0] * target[1] - direction[1] * target[0],
                     direction[0] * target[0] + direction[1] * target[1])
  if angle > math.pi / 2:
    angle -= math.pi
  elif angle < -math.pi / 2:
    angle += math.pi
  return angle
