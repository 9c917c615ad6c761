"""Pieces shared by the cx4 tasks: timing, the start of an episode, action checks."""

import numpy as np

from cx4_suite import errors
from cx4_suite import fsm

CONTROL_TIMESTEP = fsm.CONTROL_TIMESTEP  # s, one action every 10 physics steps
SUCCESS_DISTANCE = 0.03  # m, object centre to goal, the chapter's threshold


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
