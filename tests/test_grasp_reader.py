"""The one-take grasp reader against the same quantities read array by array from the data."""

import mujoco
import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import data_buffer
from cx4_suite import grasp_reader
from cx4_suite import physics as physics_lib


@pytest.fixture(name='physics')
def _physics():
  physics = physics_lib.build_physics([composers.add_object('red', 0.015, (0.25, 0.3))])
  physics.data.qvel[physics.object_ids().dof:physics.object_ids().dof + 3] = [0.3, -0.4, 1.2]
  physics.data.qvel[physics.object_ids('red').dof + 1] = 0.5
  physics.forward()
  return physics


def _reader(physics):
  return grasp_reader.GraspReader(data_buffer.DataBuffer(physics.data.ptr), grasp_reader.Gripper(
      physics.end_effector_id, physics.gripper_body_id, tuple(physics.finger_body_ids),
      physics.pad_span, physics.pad_half_width, physics.pad_half_thickness))


@pytest.mark.parametrize('name, speed', [(None, 1.3), ('red', 0.5)])
def test_the_state_of_each_object_is_its_centre_speed_and_the_tool_point(physics, name, speed):
  reader, ids = _reader(physics), physics.object_ids(name)
  for _ in range(2):  # the second read from the indices kept for the object
    centre, measured, tool, between = reader.state(ids, physics.object_half_size(name))
    assert centre == physics.data.site_xpos[ids.site].tolist()
    assert measured == pytest.approx(speed, abs=1e-12)
    assert tool == physics.data.site_xpos[physics.end_effector_id].tolist()
    assert between is False


def test_an_object_moved_into_the_pads_reads_between_and_out_again_not(physics):
  reader, ids = _reader(physics), physics.object_ids()
  gripper = physics.gripper_body_id
  rotation = physics.data.xmat[gripper].reshape(3, 3).copy()
  inside = physics.data.xpos[gripper] + rotation @ [np.mean(physics.pad_span), 0.0, 0.0]
  for position, expected in ((inside, True), (inside + rotation @ [0.0, 0.0, 0.03], False)):
    physics.set_object_pose(position, 0.0)
    physics.forward()
    assert reader.between(ids, physics.object_half_size()) is expected
    assert reader.state(ids, physics.object_half_size())[3] is expected


GRIPPER = grasp_reader.Gripper(0, 0, (0, 1), (0.01, 0.05), 0.012, 0.002)  # pads' facts, m


def _values(rotation, cube, gripper_origin, left, right):
  """What `GraspReader._read` returns, laid out as it lays it out (velocity and tool point
  zero): the cube's centre, the gripper's rotation (row-major) and origin, each finger's."""
  return np.concatenate([cube, np.zeros(6), np.ravel(rotation), gripper_origin, left,
                         right]).tolist()


def _between_by_numpy(rotation, cube, gripper_origin, left, right, half):
  x, y, z = rotation.T @ (np.subtract(cube, gripper_origin))
  gap = abs(rotation[:, 2] @ np.subtract(left, right)) - 2 * GRIPPER.pad_half_thickness
  low, high = GRIPPER.pad_span
  return bool(low - half <= x <= high + half and abs(y) <= GRIPPER.pad_half_width + half
              and abs(z) <= gap / 2)


def test_between_agrees_with_the_rotation_worked_out_by_numpy_in_any_orientation():
  random, reader, seen = np.random.RandomState(5), _reader_on_nothing(), []
  for _ in range(3000):
    quaternion = random.normal(size=4)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, quaternion / np.linalg.norm(quaternion))
    rotation = rotation.reshape(3, 3)
    origin = random.uniform(-0.5, 0.5, 3)
    local = random.uniform([-0.01, -0.04, -0.04], [0.08, 0.04, 0.04])
    opening = random.uniform(0.0, 0.06)
    fingers = [origin + rotation @ [0.03, 0.0, side * opening / 2] for side in (1, -1)]
    case = (rotation, origin + rotation @ local, origin, *fingers)
    expected = _between_by_numpy(*case, half=0.0075)
    assert reader._between(_values(*case), 0.0075) is expected  # pylint: disable=protected-access
    seen.append(expected)
  assert 300 < sum(seen) < 2700  # both answers, often


@pytest.mark.parametrize('axis, edge', [(0, 'low'), (0, 'high'), (1, 'width'), (2, 'gap')])
def test_between_holds_exactly_on_each_edge_and_not_a_hair_beyond(axis, edge):
  half, reader = 0.0075, _reader_on_nothing()
  left, right = (0.0, 0.0, 0.013), (0.0, 0.0, -0.013)
  limits = {'low': GRIPPER.pad_span[0] - half, 'high': GRIPPER.pad_span[1] + half,
            'width': GRIPPER.pad_half_width + half,
            'gap': (abs(left[2] - right[2]) - 2 * GRIPPER.pad_half_thickness) / 2}
  for beyond, inside in ((0.0, True), (1e-12, False)):
    cube = [0.03, 0.0, 0.0]
    cube[axis] = limits[edge] + (-beyond if edge == 'low' else beyond)
    values = _values(np.eye(3), cube, (0.0, 0.0, 0.0), left, right)
    assert reader._between(values, half) is inside, (edge, beyond)  # pylint: disable=protected-access


def _reader_on_nothing():
  """A reader of `GRIPPER` whose `_between` is called on hand-made values."""
  return grasp_reader.GraspReader(None, GRIPPER)
