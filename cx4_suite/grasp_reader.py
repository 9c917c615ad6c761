"""What a grasp reads of an object each control step, in one read of MuJoCo's data.

mjData keeps all its arrays in one buffer (`mjData.buffer`), so a view of that buffer from
qpos on gathers the entries of several arrays in one numpy `take`: two numpy calls where
reading each array takes two of its own (each about 1 us with the caches cooled by a
physics step).
"""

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
  pads from one `mujoco.MjData`, valid while that data is (until the physics reloads)."""

  def __init__(self, raw_data, gripper):
    self._raw_data = raw_data
    self._gripper = gripper
    self._buffer = self._buffer_view()
    self._indices = {}  # object site id -> indices into the buffer view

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

  def _buffer_view(self):
    """Returns a float64 view of mjData's buffer from qpos to the end of the last array
    `_read_indices` reads."""
    raw = self._raw_data
    end = max(self._buffer_offset(array) + array.size for array in (
        raw.qvel, raw.xpos, raw.xmat, raw.site_xpos))
    return np.lib.stride_tricks.as_strided(raw.qpos, shape=(end,), strides=(8,),
                                           writeable=False)

  def _buffer_offset(self, array):
    """Returns where mjData's float64 `array` starts, in float64s from qpos."""
    offset = (array.__array_interface__['data'][0]
              - self._raw_data.qpos.__array_interface__['data'][0])
    if offset < 0 or offset % 8 or offset // 8 + array.size > self._raw_data.nbuffer // 8:
      raise ValueError(f'mjData\'s arrays are not laid out in one buffer after qpos'
                       f' (an array at byte {offset} from qpos)')
    return offset // 8

  def _read_indices(self, ids):
    """Returns the indices, in the buffer view, of what `_read` reads of object `ids`."""
    raw, gripper = self._raw_data, self._gripper

    def entries(array, first, count):
      start = self._buffer_offset(array) + first
      return list(range(start, start + count))

    def row(array, index, width):
      return entries(array, index * width, width)

    left, right = gripper.finger_bodies
    return np.array(row(raw.site_xpos, ids.site, 3) + entries(raw.qvel, ids.dof, 3)
                    + row(raw.site_xpos, gripper.end_effector_site, 3)
                    + row(raw.xmat, gripper.gripper_body, 9)
                    + row(raw.xpos, gripper.gripper_body, 3)
                    + row(raw.xpos, left, 3) + row(raw.xpos, right, 3))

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
