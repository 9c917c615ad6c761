"""Pieces shared by the cx4 tasks: timing, the start of an episode, action checks."""

import inspect
import math

import numpy as np

from cx4_suite import errors
from cx4_suite import fsm

CONTROL_TIMESTEP = fsm.CONTROL_TIMESTEP  # s, one action every 10 physics steps
SUCCESS_DISTANCE = 0.03  # m, object centre to goal, the chapter's threshold
VALUE_AT_MARGIN = 0.1  # reward at `margin` beyond the bounds, as dm_control's default
_GAUSSIAN_SCALE = math.sqrt(-2 * math.log(VALUE_AT_MARGIN))


def start_arm(physics, joint_positions, finger_opening):
  """Puts the arm at rest at `joint_positions` with the fingers at `finger_opening`.

  The servo targets are set to the same values so the first step holds the pose.
  """
  data = physics.data
  data.qpos[physics.arm_qpos_adr] = joint_positions
  data.qpos[physics.finger_qpos_adr] = finger_opening
  data.qvel[:] = 0.0
  physics.set_arm_targets(joint_positions)
  physics.set_gripper_opening(finger_opening)


def check_action(action, spec):
  """Returns `action` as a float array if it matches `spec` exactly.

  Raises:
    InvalidActionError: on a wrong shape, a non-finite entry, or an entry outside
      the spec's bounds (actions are never clipped).
  """
  try:
    array = np.asarray(action, dtype=float)
  except (TypeError, ValueError):
    raise errors.InvalidActionError(
        f'action must be {spec.shape[0]} numbers, got {action!r}') from None
  if array.shape != spec.shape:
    raise errors.InvalidActionError(
        f'action must have shape {spec.shape}, got shape {array.shape}')
  if not np.all(np.isfinite(array)):
    raise errors.InvalidActionError(f'action must be finite, got {array.tolist()}')
  outside = (array < spec.minimum) | (array > spec.maximum)
  if np.any(outside):
    i = int(np.argmax(outside))
    raise errors.InvalidActionError(
        f'action[{i}] = {float(array[i])!r} is outside its range'
        f' [{spec.minimum[i]:g}, {spec.maximum[i]:g}]')
  return array


def variant(factory, name, doc, fixed=(), **defaults):
  """Returns `factory` under another name, with some kwargs fixed and others re-defaulted.

  Args:
    factory: a task factory.
    name: the variant's task name.
    doc: its one-line description.
    fixed: kwarg names whose values in `defaults` cannot be overridden; they are
      left out of the variant's signature.
    **defaults: new default values.
  """
  signature = inspect.signature(factory)
  parameters = [parameter.replace(default=defaults.get(key, parameter.default))
                for key, parameter in signature.parameters.items() if key not in fixed]

  def build(**kwargs):
    return factory(**{**defaults, **kwargs})

  build.__signature__ = signature.replace(parameters=parameters)
  build.__name__ = build.__qualname__ = name
  build.__doc__ = doc
  return build


def gaussian_tolerance(x, upper, margin):
  """Returns dm_control's `rewards.tolerance(x, (0, upper), margin, 'gaussian')` for x >= 0.

  The library function handles arrays and checks its arguments on every call,
  about 30 us a control step; this is the same formula for one number (a test
  compares the two).
  """
  if x <= upper:
    return 1.0
  distance = (x - upper) / margin * _GAUSSIAN_SCALE
  return math.exp(-0.5 * distance * distance)
