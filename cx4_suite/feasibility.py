"""Can the gripper physically hold the object? The chapter's 21.4 check.

The net gap between the finger pads is measured on the compiled model (finger
body positions, less the pad thicknesses) rather than computed from a formula,
and set against the object's width. Every grasp needs the object narrower than
the gap the gripper approaches with, by a margin, so the fingers pass around it
(a 50 mm cube cannot be welded between fingers 42 mm apart); a friction grasp
also needs it wider than the fully closed gap, by a margin, so the fingers can
squeeze it. The clearances of a top-down grasp (finger tips above the floor,
palm above the object) are measured on the compiled model too.
"""

from typing import NamedTuple

import mujoco

DEFAULT_MARGIN = 0.002  # m required on each side of the comparison


class GraspCheck(NamedTuple):
  """Object width against the gripper's gaps, all in m."""
  object_width: float
  closed_gap: float  # at opening 0
  open_gap: float  # at the opening the gripper approaches with
  squeeze: float  # object_width - closed_gap: how far the fingers can press in
  clearance: float  # open_gap - object_width: room on the way down
  margin: float  # required for both squeeze and clearance

  @property
  def friction_feasible(self):
    """Whether a friction grasp has the margin on both sides."""
    return self.squeeze >= self.margin and self.clearance >= self.margin

  @property
  def weld_feasible(self):
    """Whether the open fingers pass around the object with the margin, as a weld grasp needs."""
    return self.clearance >= self.margin

  def feasible(self, grasp):
    """Whether a grasp of mode `grasp` ('weld' or 'friction') can close on the object.

    Raises:
      KeyError: for any other mode.
    """
    return {'weld': self.weld_feasible, 'friction': self.friction_feasible}[grasp]

  def verdict(self, grasp='friction'):
    """Returns a one-line verdict in the chapter's terms for a grasp of mode `grasp`."""
    numbers = (f'object {self.object_width * 1000:.1f} mm, closed gap'
               f' {self.closed_gap * 1000:.1f} mm, open gap {self.open_gap * 1000:.1f} mm,'
               f' squeeze {self.squeeze * 1000:+.1f} mm, clearance'
               f' {self.clearance * 1000:+.1f} mm, margin required {self.margin * 1000:.1f} mm')
    if self.feasible(grasp):
      return f'{grasp} grasp feasible: {numbers}'
    if self.clearance < self.margin:
      return f'object too wide to pass between the open fingers: {numbers}'
    if abs(self.squeeze) < 1e-6:
      return (f'zero squeeze margin, the limit case: a friction grasp cannot hold in'
              f' practice (use a weld): {numbers}')
    return f'object too narrow for the fingers to squeeze: {numbers}'


def finger_gap(physics, opening):
  """Returns the net gap (m) between the pads with both fingers at `opening` (m).

  Measured on a scratch copy of the state, in the gripper's frame, so the
  simulation is not touched and the arm's pose does not matter.
  """
  raw_model = physics.model.ptr
  data = mujoco.MjData(raw_model)
  data.qpos[:] = physics.data.qpos
  data.qpos[physics.finger_qpos_adr] = opening
  mujoco.mj_kinematics(raw_model, data)
  left, right = physics.finger_body_ids
  rotation = data.xmat[physics.gripper_body_id].reshape(3, 3)
  separation = rotation.T @ (data.xpos[left] - data.xpos[right])
  # Rounded to a nanometre so that an exact fit reads as a zero margin, not -0.0.
  return round(float(abs(separation[2]) - 2 * physics.pad_half_thickness), 9)


def check_grasp(physics, open_opening=None, margin=DEFAULT_MARGIN, object_name=None):
  """Returns the `GraspCheck` of the physics' object `object_name` against its gripper.

  Args:
    physics: a cx4 `Physics`.
    open_opening: the finger opening (m) the gripper approaches with; by default
      the fingers' full travel.
    margin: required squeeze and clearance (m).
    object_name: the object (None: the scene's default).
  """
  if open_opening is None:
    open_opening = float(physics.finger_joint_range[0][1])
  width = 2 * physics.object_half_size(object_name)
  closed = finger_gap(physics, 0.0)
  opened = finger_gap(physics, open_opening)
  return GraspCheck(width, closed, opened, width - closed, opened - width, margin)


class ToolReach(NamedTuple):
  """How far the gripper's parts reach along a top-down tool axis, from the tool point (m)."""
  finger_tips: float  # below the tool point
  palm: float  # the palm's face towards the object, above the tool point


def tool_reach(physics):
  """Returns the `ToolReach` of the compiled gripper (the tool axis is the site's -X)."""
  raw = physics.model.ptr
  site_x = float(raw.site_pos[physics.end_effector_id][0])
  pad_tip = float(physics.pad_span[0])
  palm_x = float(raw.geom_pos[physics.palm_geom_id][0])
  palm_half = float(raw.geom_size[physics.palm_geom_id][0])
  # The tool axis is -X: the pads' far end lies beyond the site, the palm's face before it.
  return ToolReach(finger_tips=site_x - pad_tip, palm=(palm_x - palm_half) - site_x)
