"""The one-take grasp reader against the same quantities read array by array from the data."""

import types

import mujoco
import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import contacts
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


def _gripper(physics):
  return grasp_reader.Gripper(
      physics.end_effector_id, physics.gripper_body_id, tuple(physics.finger_body_ids),
      tuple(physics.finger_geom_ids), physics.pad_span, physics.pad_half_width,
      physics.pad_half_thickness)


def _reader(physics, data=None):
  raw = physics.data.ptr
  return grasp_reader.GraspReader(physics.model.ptr, raw if data is None else data,
                                  data_buffer.DataBuffer(raw), _gripper(physics))


@pytest.mark.parametrize('name, speed', [(None, 1.3), ('red', 0.5)])
def test_the_state_of_each_object_is_its_centre_speed_and_the_tool_point(physics, name, speed):
  reader, ids = _reader(physics), physics.object_ids(name)
  for _ in range(2):  # the second read from the indices kept for the object
    state = reader.state(ids, physics.object_half_size(name))
    assert state.position == physics.data.site_xpos[ids.site].tolist()
    assert state.speed == pytest.approx(speed, abs=1e-12)
    assert state.tool == physics.data.site_xpos[physics.end_effector_id].tolist()
    assert state.between is False and state.contacts == (False, False)
  assert len(reader.indices(ids)) == grasp_reader.READ_SIZE == 36
  values = physics.buffer.take(reader.indices(ids)).tolist() + [9.0]  # entries after its own
  assert reader.state_of(values, ids, physics.object_half_size(name)) == state


class _ContactList:
  """A stand-in mjData whose contact list is the real one's, counting each time it is read."""

  def __init__(self, data):
    self._data, self.reads = data, 0

  @property
  def contact(self):
    self.reads += 1
    return self._data.contact


def test_a_pad_pressed_into_the_object_reads_the_contact_list_and_touches_it(physics):
  ids, half = physics.object_ids(), physics.object_half_size()
  left_pad = physics.finger_geom_ids[0]
  axis = physics.data.geom_xmat[left_pad].reshape(3, 3)[:, 2]  # across the pad's thickness
  for side in (1.0, -1.0):  # one face of the pad or the other, whichever faces the cube
    centre = physics.data.geom_xpos[left_pad] + side * axis * (
        physics.pad_half_thickness + half - 0.001)
    physics.set_object_pose(centre, 0.0)
    physics.forward()
    if physics.finger_contacts()[0]:
      break
  data = _ContactList(physics.data.ptr)
  state = _reader(physics, data).state(ids, half)
  assert state.contacts == physics.finger_contacts() and state.contacts[0] is True
  assert data.reads == 1


def test_pads_beyond_their_reach_of_the_object_leave_the_contact_list_unread(physics):
  data = _ContactList(physics.data.ptr)
  state = _reader(physics, data).state(physics.object_ids(), physics.object_half_size())
  assert state.contacts == (False, False) and data.reads == 0


@pytest.mark.parametrize('pad, margin', [(0, 0.0), (1, 0.0), (0, 0.004)])
def test_the_contact_list_is_read_from_each_pads_reach_on_and_not_a_hair_beyond(
    physics, pad, margin):
  ids, half = physics.object_ids(), physics.object_half_size()
  physics.model.geom_margin[ids.geom] = margin  # a margin of the object's widens the reach
  pad_geom = physics.finger_geom_ids[pad]
  reach = contacts.contact_reach(physics.model.ptr, ids.geom, pad_geom)
  other = physics.finger_geom_ids[1 - pad]
  outward = physics.data.geom_xpos[pad_geom] - physics.data.geom_xpos[other]
  outward /= np.linalg.norm(outward)  # away from the other pad, which stays out of reach
  slanted = outward + [0.3, -0.4, 0.5]  # along no world axis: every coordinate counts
  slanted /= np.linalg.norm(slanted)
  assert slanted @ outward > 0.5 and np.all(np.abs(slanted) > 0.1)
  for beyond, read in ((-1e-9, 1), (1e-9, 0)):
    physics.set_object_pose(physics.data.geom_xpos[pad_geom] + slanted * (reach + beyond), 0.0)
    physics.forward()
    assert np.linalg.norm(physics.data.geom_xpos[ids.geom] - physics.data.geom_xpos[pad_geom]
                          ) == pytest.approx(reach + beyond, abs=1e-12)
    data = _ContactList(physics.data.ptr)
    _reader(physics, data).state(ids, half)
    assert data.reads == read, beyond


@pytest.mark.parametrize('geom', [0, 2])  # the object's, a pad's
def test_a_geom_without_a_bounding_radius_has_the_contact_list_read_from_anywhere(geom):
  radii = np.full(4, 0.01)
  radii[geom] = 0.0  # a plane's or a height field's
  model = types.SimpleNamespace(geom_rbound=radii, geom_margin=np.zeros(4),
                                pair_margin=np.zeros(0),
                                opt=types.SimpleNamespace(enableflags=0, o_margin=0.0))
  data = types.SimpleNamespace(contact=types.SimpleNamespace(
      geom=np.array([[0, 2]], dtype=np.int32)), ncon=1)
  reader = grasp_reader.GraspReader(model, data, None, GRIPPER)
  far = [0.0] * 27 + [0.0, 0.0, 0.0] + [5.0, 5.0, 5.0] + [-5.0, 5.0, 5.0]  # pads 8.7 m off
  assert reader._touching(far, 0) == (True, False)  # pylint: disable=protected-access
  radii[geom] = 0.01
  assert grasp_reader.GraspReader(model, data, None, GRIPPER)._touching(  # pylint: disable=protected-access
      far, 0) == (False, False)


def test_the_reach_follows_an_object_whose_size_the_episode_drew(physics):
  ids, half = physics.object_ids(), physics.object_half_size()
  pad_geom = physics.finger_geom_ids[0]
  reader = _reader(physics, _ContactList(physics.data.ptr))
  reach = contacts.contact_reach(physics.model.ptr, ids.geom, pad_geom)
  physics.set_object_pose(physics.data.geom_xpos[pad_geom] + [0.0, 0.0, reach + 0.005], 0.0)
  physics.forward()
  reader.state(ids, half)
  physics.model.geom_rbound[ids.geom] += 0.01  # as a drawn half-size writes it
  reader.state(ids, half)
  assert reader._data.reads == 1  # pylint: disable=protected-access


def test_the_pads_contacts_equal_the_full_scan_at_every_step_of_grasps_and_pushes():
  from cx4_suite import episodes, suite  # pylint: disable=import-outside-toplevel
  seen = set()
  for task, policy in (('pick_place', 'expert'), ('pick_place_friction', 'expert'),
                       ('pick_place', 'random')):
    env = suite.load('cx4', task, task_kwargs={'controller': 'agent', 'random': 4,
                                               'randomize': True})
    physics, random = env.physics, np.random.RandomState(2)
    act = episodes.expert_policy(env) if policy == 'expert' else (
        lambda _: random.uniform(-1, 1, 7))
    time_step = env.reset()
    while not time_step.last():
      state = physics.grasp_state()
      assert state.contacts == physics.finger_contacts()
      seen.add(state.contacts)
      time_step = env.step(act(time_step))
  assert {(False, False), (True, True)} <= seen


def test_an_object_moved_into_the_pads_reads_between_and_out_again_not(physics):
  reader, ids = _reader(physics), physics.object_ids()
  gripper = physics.gripper_body_id
  rotation = physics.data.xmat[gripper].reshape(3, 3).copy()
  inside = physics.data.xpos[gripper] + rotation @ [np.mean(physics.pad_span), 0.0, 0.0]
  for position, expected in ((inside, True), (inside + rotation @ [0.0, 0.0, 0.03], False)):
    physics.set_object_pose(position, 0.0)
    physics.forward()
    assert reader.between(ids, physics.object_half_size()) is expected
    assert reader.state(ids, physics.object_half_size()).between is expected


GRIPPER = grasp_reader.Gripper(0, 0, (0, 1), (2, 3), (0.01, 0.05), 0.012, 0.002)  # pads' facts, m


def _values(rotation, cube, gripper_origin, left, right):
  """What `GraspReader.indices` lists, laid out as it lays it out (velocity, tool point and
  geom centres zero): the cube's centre, the gripper's rotation (row-major) and origin,
  each finger's."""
  return np.concatenate([cube, np.zeros(6), np.ravel(rotation), gripper_origin, left,
                         right, np.zeros(9)]).tolist()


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
  model = types.SimpleNamespace(geom_rbound=np.full(4, 0.01), geom_margin=np.zeros(4),
                                pair_margin=np.zeros(0), opt=types.SimpleNamespace(
                                    enableflags=0, o_margin=0.0))
  return grasp_reader.GraspReader(model, None, None, GRIPPER)
