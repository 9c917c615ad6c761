"""What a grasp reads of an object each control step, in one take of MuJoCo's data
(`data_buffer.DataBuffer`): where it is, how fast it moves, the tool point, whether it lies
between the pads and which pads touch it."""

import math
from typing import NamedTuple

import numpy as np

from cx4_suite import contacts

READ_SIZE = 36  # floats `GraspReader.indices` lists, in `state_of`'s order


class Gripper(NamedTuple):
  """The gripper's parts and the pads' extent, as `Physics` resolves them at a reload."""
  end_effector_site: int
  gripper_body: int
  finger_bodies: tuple  # (left, right) body ids
  pad_geoms: tuple  # (left, right) geom ids
  pad_span: tuple  # (low, high) extent of the pads along the tool axis, gripper frame (m)
  pad_half_width: float  # across the tool axis (m)
  pad_half_thickness: float  # along the fingers' separation (m)


class GraspState(NamedTuple):
  """An object's grasp facts at one moment, as plain values."""
  position: list  # m, its centre
  speed: float  # m/s, its centre's
  tool: list  # m, the tool point
  between: bool  # it lies between the pads
  contacts: tuple  # (left, right): whether each pad touches it


class GraspReader:
  """Reads the `GraspState` of an object from a `data_buffer.DataBuffer` and the contacts of
  the same `mujoco.MjData`, valid while that data is (until the physics reloads).

  The contact list is read only when a pad's centre is within `contacts.contact_reach` of
  the object's: farther apart, neither pad can touch it.
  """

  def __init__(self, raw_model, raw_data, buffer, gripper):
    self._data, self._buffer = raw_data, buffer
    self._radii = raw_model.geom_rbound  # m, a view: a scene's variation writes it
    self._gripper = gripper
    self._indices = {}  # object site id -> indices into the buffer
    # m: each pad's part of its `contacts.contact_reach` to an object, all but the object's
    # bounding radius (which a scene's variation may change from episode to episode)
    margin = contacts.largest_margin(raw_model)
    self._pad_reach = tuple((float(raw_model.geom_rbound[pad]) + margin) * contacts.REACH_SLACK
                            if raw_model.geom_rbound[pad] > 0 else math.inf
                            for pad in gripper.pad_geoms)

  def indices(self, ids):
    """Returns the READ_SIZE buffer indices (an integer array) whose entries, taken in
    order, `state_of` reads for the object of `ObjectIds` `ids`: its centre, its linear
    velocity, the tool point, the gripper's rotation matrix and position, each finger
    body's position, and the centres of the object's geom and of each pad."""
    indices = self._indices.get(ids.site)
    if indices is None:
      indices = self._indices[ids.site] = self._read_indices(ids)
    return indices

  def _read_indices(self, ids):
    """`indices`, worked out."""
    buffer, gripper = self._buffer, self._gripper
    left, right = gripper.finger_bodies
    left_pad, right_pad = gripper.pad_geoms
    return np.array(buffer.row('site_xpos', ids.site) + buffer.entries('qvel', ids.dof, 3)
                    + buffer.row('site_xpos', gripper.end_effector_site)
                    + buffer.row('xmat', gripper.gripper_body)
                    + buffer.row('xpos', gripper.gripper_body)
                    + buffer.row('xpos', left) + buffer.row('xpos', right)
                    + buffer.row('geom_xpos', ids.geom) + buffer.row('geom_xpos', left_pad)
                    + buffer.row('geom_xpos', right_pad), dtype=np.intp)

  def state(self, ids, half):
    """Returns the `GraspState` now of the object of `ObjectIds` `ids`, a cube of half-size
    `half` (m)."""
    return self.state_of(self._buffer.take(self.indices(ids)).tolist(), ids, half)

  def state_of(self, values, ids, half):
    """Returns the `GraspState` of the object of `ObjectIds` `ids`, a cube of half-size
    `half` (m), from `values`: floats whose first READ_SIZE are the entries of `indices(ids)`
    read this step."""
    vx, vy, vz = values[3:6]
    return GraspState(values[0:3], (vx * vx + vy * vy + vz * vz) ** 0.5, values[6:9],
                      self._between(values, half), self._touching(values, ids.geom))

  def between(self, ids, half):
    """Whether the object of `ObjectIds` `ids`, a cube of half-size `half` (m), lies between
    the pads: its centre between the pads' planes and the cube overlapping the pads'
    extent along the tool axis and across it."""
    return self._between(self._buffer.take(self.indices(ids)).tolist(), half)

  def _between(self, values, half):
    """`between` from `state_of`'s `values`: the object's centre in the gripper's frame
    (the rotation's transpose times its offset), an axis at a time, against the pads."""
    sx, sy, sz = values[0:3]
    r = values[9:18]
    gx, gy, gz = values[18:21]
    dx, dy, dz = sx - gx, sy - gy, sz - gz
    gripper = self._gripper
    low, high = gripper.pad_span
    if not low - half <= r[0] * dx + r[3] * dy + r[6] * dz <= high + half:
      return False
    if abs(r[1] * dx + r[4] * dy + r[7] * dz) > gripper.pad_half_width + half:
      return False
    lx, ly, lz = values[21:24]
    rx, ry, rz = values[24:27]
    separation = abs(r[2] * (lx - rx) + r[5] * (ly - ry) + r[8] * (lz - rz))
    z = r[2] * dx + r[5] * dy + r[8] * dz
    return abs(z) <= (separation - 2 * gripper.pad_half_thickness) / 2

  def _touching(self, values, geom):
    """(left, right): whether each pad touches geom `geom`, from `state_of`'s `values`
    and, where a pad's centre is within `contacts.contact_reach` of the geom's, the
    contact list."""
    radius = self._radii.item(geom) * contacts.REACH_SLACK
    if radius <= 0.0:  # a plane or a height field: it can touch from anywhere
      return contacts.pads_touching(self._data, geom, self._gripper.pad_geoms)
    ox, oy, oz = values[27:30]
    for start, pad_reach in zip((30, 33), self._pad_reach):
      px, py, pz = values[start:start + 3]
      reach = radius + pad_reach
      if (px - ox) ** 2 + (py - oy) ** 2 + (pz - oz) ** 2 <= reach * reach:
        return contacts.pads_touching(self._data, geom, self._gripper.pad_geoms)
    return (False, False)
