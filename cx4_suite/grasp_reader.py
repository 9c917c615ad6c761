"""What a grasp reads of an object each control step, in one take of MuJoCo's data
(`data_buffer.DataBuffer`)."""

from typing import NamedTuple

import numpy as np


class Gripper(NamedTuple):
  """The gripper's parts and the pads' extent, as `Physics` resolves them at a reload."""
  end_effector_site: int
  gripper_body: int
  finger_bodies: tuple  # (left, right) body ids
  pad_span: tuple  # (low, high) extent of the pads along the tool axis, gripper frame (m)
  pad_half_width: float  # across the tool axis (m)
  pad_half_thickness: float  # along the fingers' separation (m)


class GraspReader:
  """Reads an object's centre, speed, the tool point and whether the object lies between the
  pads from a `data_buffer.DataBuffer`, valid while its data is (until the physics reloads)."""

  def __init__(self, buffer, gripper):
    self._buffer = buffer
    self._gripper = gripper
    self._indices = {}  # object site id -> indices into the buffer

  def state(self, ids, half):
    """Returns (centre (m, three floats), linear speed (m/s), tool point (m, three floats),
    whether it lies between the pads) of the object of `ObjectIds` `ids`, a cube of
    half-size `half` (m)."""
    values = self._read(ids)
    vx, vy, vz = values[3:6]
    return (values[0:3], (vx * vx + vy * vy + vz * vz) ** 0.5, values[6:9],
            self._between(values, half))

  def between(self, ids, half):
    """Whether the object of `ObjectIds` `ids`, a cube of half-size `half` (m), lies between
    the pads: its centre between the pads' planes and the cube overlapping the pads'
    extent along the tool axis and across it."""
    return self._between(self._read(ids), half)

  def _read(self, ids):
    """Returns the object's centre, its linear velocity, the tool point, the gripper's
    rotation matrix, the gripper's position and each finger body's, as one list."""
    indices = self._indices.get(ids.site)
    if indices is None:
      indices = self._indices[ids.site] = self._read_indices(ids)
    return self._buffer.take(indices).tolist()

  def _read_indices(self, ids):
    """Returns the indices, in the buffer, of what `_read` reads of object `ids`."""
    buffer, gripper = self._buffer, self._gripper
    left, right = gripper.finger_bodies
    return np.array(buffer.row('site_xpos', ids.site) + buffer.entries('qvel', ids.dof, 3)
                    + buffer.row('site_xpos', gripper.end_effector_site)
                    + buffer.row('xmat', gripper.gripper_body)
                    + buffer.row('xpos', gripper.gripper_body)
                    + buffer.row('xpos', left) + buffer.row('xpos', right))

  def _between(self, values, half):
    """`between` from `_read`'s `values`."""
    sx, sy, sz = values[0:3]
    r = values[9:18]
    gx, gy, gz = values[18:21]
    dx, dy, dz = sx - gx, sy - gy, sz - gz
    x = r[0] * dx + r[3] * dy + r[6] * dz  # the rotation's transpose times the offset
    y = r[1] * dx + r[4] * dy + r[7] * dz
    z = r[2] * dx + r[5] * dy + r[8] * dz
    gripper = self._gripper
    low, high = gripper.pad_span
    if not (low - half <= x <= high + half and abs(y) <= gripper.pad_half_width + half):
      return False
    lx, ly, lz = values[21:24]
    rx, ry, rz = values[24:27]
    separation = abs(r[2] * (lx - rx) + r[5] * (ly - ry) + r[8] * (lz - rz))
    return abs(z) <= (separation - 2 * gripper.pad_half_thickness) / 2
