"""The one-take view of mjData's buffer: each array's rows where MuJoCo keeps them, a take
that copies, and data that is not one buffer refused."""

import types

import numpy as np
import pytest

from cx4_suite import data_buffer
from cx4_suite import physics as physics_lib


@pytest.fixture(name='physics')
def _physics():
  physics = physics_lib.build_physics()
  physics.data.qvel[:] = np.arange(physics.model.nv) * 0.1
  physics.forward()
  return physics


@pytest.mark.parametrize('array', sorted(data_buffer.ARRAYS))
def test_every_row_of_every_array_reads_as_mujoco_holds_it(physics, array):
  buffer = data_buffer.DataBuffer(physics.data.ptr)
  values = getattr(physics.data.ptr, array).reshape(-1, data_buffer.ARRAYS[array])
  for index in range(len(values)):
    np.testing.assert_array_equal(buffer.take(np.array(buffer.row(array, index))), values[index])


def test_entries_run_across_rows_and_a_take_is_a_copy(physics):
  buffer = data_buffer.DataBuffer(physics.data.ptr)
  indices = np.array(buffer.entries('qvel', 2, 5) + buffer.row('site_xpos', 1))
  taken = buffer.take(indices)
  np.testing.assert_array_equal(taken, np.concatenate([physics.data.qvel[2:7],
                                                       physics.data.site_xpos[1]]))
  taken += 1.0
  np.testing.assert_array_equal(physics.data.qvel[2:7], np.arange(2, 7) * 0.1)


def test_the_view_follows_the_data_and_cannot_write_it(physics):
  buffer = data_buffer.DataBuffer(physics.data.ptr)
  index = np.array(buffer.entries('qpos', 0, 1))
  physics.data.qpos[0] = 0.25
  assert buffer.take(index).tolist() == [0.25]
  with pytest.raises(ValueError, match='read-only'):
    buffer._view[0] = 1.0  # pylint: disable=protected-access


def test_data_whose_arrays_are_not_one_buffer_after_qpos_is_refused():
  raw = types.SimpleNamespace(nbuffer=64, **{name: np.zeros(6 * width)
                                             for name, width in data_buffer.ARRAYS.items()})
  with pytest.raises(ValueError, match='float64 arrays must lie in one buffer after qpos'):
    data_buffer.DataBuffer(raw)


def test_the_indices_of_a_view_read_its_entries_strided_ones_too(physics):
  buffer, raw = data_buffer.DataBuffer(physics.data.ptr), physics.data.ptr
  for view in (physics.views.joint_velocities, physics.views.end_effector_position,
               raw.site_xmat[physics.end_effector_id][2::3]):
    np.testing.assert_array_equal(buffer.take(np.array(buffer.indices_of(view))), view)


def test_a_view_that_is_not_one_row_of_float64s_in_the_buffer_is_refused(physics):
  buffer, raw = data_buffer.DataBuffer(physics.data.ptr), physics.data.ptr
  with pytest.raises(ValueError, match='float64 arrays must lie in one buffer'):
    buffer.indices_of(raw.eq_active)
  with pytest.raises(ValueError, match='float64 arrays must lie in one buffer'):
    buffer.indices_of(np.zeros(3))
  with pytest.raises(ValueError, match='one row of float64s'):
    buffer.indices_of(raw.site_xmat[:2])


def _laid_out(floats, nbuffer, misaligned=None):
  """A stand-in mjData whose arrays lie in one buffer of `floats` float64s (each of ARRAYS
  six entries long, in turn), stating `nbuffer` bytes; `misaligned` names an array moved
  4 bytes on."""
  memory = np.zeros(floats * 8 + 8, dtype=np.uint8)
  arrays, start = {}, 0
  for name in data_buffer.ARRAYS:
    shift = 4 if name == misaligned else 0
    arrays[name] = np.frombuffer(memory.data, dtype=np.float64, count=6, offset=start + shift)
    start += 48
  return types.SimpleNamespace(nbuffer=nbuffer, **arrays)


def test_arrays_that_end_exactly_at_the_buffers_end_are_read_one_float_beyond_refused():
  floats = 6 * len(data_buffer.ARRAYS)
  buffer = data_buffer.DataBuffer(_laid_out(floats, floats * 8))
  last = list(data_buffer.ARRAYS)[-1]
  assert buffer.entries(last, 5, 1) == [floats - 1]
  with pytest.raises(ValueError, match='float64 arrays must lie in one buffer'):
    data_buffer.DataBuffer(_laid_out(floats, floats * 8 - 8))


def test_an_array_not_on_a_float64_boundary_of_the_buffer_is_refused():
  floats = 6 * len(data_buffer.ARRAYS) + 1
  with pytest.raises(ValueError, match='at byte 100 from qpos'):
    data_buffer.DataBuffer(_laid_out(floats, floats * 8, misaligned='xpos'))
