"""One read of several of MuJoCo's per-step arrays at once.

mjData keeps all its arrays in one buffer (`mjData.buffer`), so a view of that buffer from
qpos on gathers the entries of several arrays in one numpy `take`: one call where reading
each array takes two of its own (each about 1 us with the caches cooled by a physics step).
"""

import numpy as np

# The float64 arrays of mjData a read may reach, each with the width of its rows.
ARRAYS = {'qpos': 1, 'qvel': 1, 'xpos': 3, 'xquat': 4, 'xmat': 9, 'geom_xpos': 3,
          'site_xpos': 3, 'site_xmat': 9, 'subtree_com': 3, 'cvel': 6}


class DataBuffer:
  """A read-only float64 view of one `mujoco.MjData`'s buffer from qpos to the end of the
  last of `ARRAYS`, and where each of them lies in it; valid while that data is."""

  def __init__(self, raw_data):
    self._raw_data = raw_data
    self._base = raw_data.qpos.__array_interface__['data'][0]
    self._offsets = {name: self._offset(getattr(raw_data, name)) for name in ARRAYS}
    end = max(self._offsets[name] + getattr(raw_data, name).size for name in ARRAYS)
    self._view = np.lib.stride_tricks.as_strided(raw_data.qpos, shape=(end,), strides=(8,),
                                                 writeable=False)

  def _offset(self, array):
    """Returns where mjData's float64 `array` (or a view of one) starts, in float64s from
    qpos."""
    offset = array.__array_interface__['data'][0] - self._base
    if (array.dtype != np.float64 or offset < 0 or offset % 8
        or offset // 8 + array.size > self._raw_data.nbuffer // 8):
      raise ValueError(f'mjData\'s float64 arrays must lie in one buffer after qpos; got an'
                       f' array of {array.dtype} at byte {offset} from qpos')
    return offset // 8

  def entries(self, array, first, count):
    """Returns the buffer indices of `count` entries of mjData's `array` (a name of
    `ARRAYS`) from its flat index `first` on."""
    start = self._offsets[array] + first
    return list(range(start, start + count))

  def row(self, array, index):
    """Returns the buffer indices of row `index` of mjData's `array` (a name of `ARRAYS`)."""
    width = ARRAYS[array]
    return self.entries(array, index * width, width)

  def indices_of(self, view):
    """Returns the buffer indices of the entries of `view`, a one-dimensional view of one of
    `ARRAYS` (a row of `physics.views`, or a strided slice of one)."""
    start = self._offset(view)
    step, remainder = divmod(view.strides[0], 8)
    if view.ndim != 1 or remainder:
      raise ValueError(f'a view of one row of float64s is read; got shape {view.shape},'
                       f' strides {view.strides}')
    return [start + index * step for index in range(view.size)]

  def take(self, indices):
    """Returns a new array of the buffer's entries at `indices` (an integer array)."""
    return self._view.take(indices)
