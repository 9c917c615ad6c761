"""The one-take grasp reader against the same quantities read array by array from the data."""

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
