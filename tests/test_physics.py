"""The Physics' named accessors: the scene's parts by name, several objects and goals each with
their own weld and site."""

import collections
import concurrent.futures
import pickle

import mujoco
import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import model
from cx4_suite import physics as physics_lib


def test_each_added_object_has_a_weld_of_its_own_found_by_name():
  physics = physics_lib.build_physics([composers.add_object('red', 0.01, (0.2, 0.35)),
                                       composers.add_goal('bin_a', (0.2, 0.0, 0.0))])
  assert physics.object_names() == ('target_object', 'red')
  assert physics.goal_names() == ('goal_position', 'bin_a')
  np.testing.assert_allclose(physics.object_position('red'), [0.2, 0.35, 0.01])
  np.testing.assert_allclose(physics.goal_position('bin_a'), [0.2, 0.0, 0.0])
  assert physics.object_half_size('red') == 0.01
  physics.activate_weld('red')
  assert physics.weld_active('red') and not physics.weld_active()
  physics.release_welds()
  assert not physics.weld_active('red')
  with pytest.raises(errors.UnknownNameError,
                     match="no object 'green'; its objects: target_object, red"):
    physics.object_position('green')
  with pytest.raises(errors.UnknownNameError, match="no goal 'bin_b'"):
    physics.goal_position('bin_b')


def test_an_added_goal_is_a_visible_site_shaped_as_the_scenes_goal():
  physics = physics_lib.build_physics([composers.add_goal('bin_a', (0.2, 0.0, 0.0))])
  model = physics.model
  added, scene = model.name2id('bin_a', 'site'), model.name2id('goal_position', 'site')
  assert model.site_type[added] == model.site_type[scene]
  np.testing.assert_array_equal(model.site_size[added], model.site_size[scene])
  assert model.site_rgba[added][3] > 0 and model.site_group[added] == model.site_group[scene]


@pytest.mark.parametrize('accessor', ['joint_positions', 'arm_joint_positions',
                                      'end_effector_position', 'object_position',
                                      'object_quaternion', 'goal_position', 'finger_axis',
                                      'object_rotation'])
def test_every_accessor_returns_a_copy_never_a_view(accessor):
  physics = physics_lib.build_physics()
  physics.forward()
  value = getattr(physics, accessor)()
  before = value.copy()
  value += 1.0
  np.testing.assert_array_equal(getattr(physics, accessor)(), before)


def _between_by_numpy(physics, name=None):
  """Whether object `name` lies between the pads, computed anew from the poses with numpy."""
  gripper = physics.gripper_body_id
  rotation = physics.data.xmat[gripper].reshape(3, 3)
  x, y, z = rotation.T @ (physics.object_position(name) - physics.data.xpos[gripper])
  left, right = physics.finger_body_ids
  gap = abs(rotation[:, 2] @ (physics.data.xpos[left] - physics.data.xpos[right]))
  half = physics.object_half_size(name)
  low, high = physics.pad_span
  return bool(low - half <= x <= high + half and abs(y) <= physics.pad_half_width + half
              and abs(z) <= (gap - 2 * physics.pad_half_thickness) / 2)


def test_grasp_state_reads_what_the_accessors_and_the_poses_say_over_an_episode():
  from cx4_suite import suite  # pylint: disable=import-outside-toplevel
  env = suite.load('cx4', 'pick_place_friction', task_kwargs={'random': 0})
  env.reset()
  physics, seen = env.physics, set()
  for _ in range(400):
    env.step(np.zeros(0))
    position, speed, tool, between, touching = physics.grasp_state()
    assert touching == physics.finger_contacts()
    assert position == physics.object_position().tolist()
    assert tool == physics.end_effector_position().tolist()
    assert speed == pytest.approx(np.linalg.norm(physics.data.qvel[
        physics.object_ids().dof:physics.object_ids().dof + 3]), abs=1e-15)
    assert between is _between_by_numpy(physics) is physics.object_between_fingers()
    seen.add((between, touching))
  assert {(True, (True, True)), (False, (False, False))} <= seen  # the episode grasps the cube


@pytest.mark.parametrize('axis, edge', [(0, 'high'), (1, 'width')])
def test_between_fingers_holds_just_inside_the_pads_extent_not_just_outside(axis, edge):
  physics = physics_lib.build_physics()
  physics.forward()
  gripper = physics.gripper_body_id
  rotation = physics.data.xmat[gripper].reshape(3, 3).copy()
  origin = physics.data.xpos[gripper].copy()
  half = physics.object_half_size()
  limit = (physics.pad_span[1] if edge == 'high' else physics.pad_half_width) + half
  centre = np.array([np.mean(physics.pad_span), 0.0, 0.0])
  for offset, inside in ((-1e-4, True), (1e-4, False)):
    local = centre.copy()
    local[axis] = limit + offset
    physics.set_object_pose(origin + rotation @ local, 0.0)
    physics.forward()
    assert physics.object_between_fingers() is inside, (axis, offset)
    assert physics.grasp_state().between is inside


def test_grasp_state_follows_a_copy_and_an_unpickled_physics_not_the_first_data():
  physics = physics_lib.build_physics()
  physics.forward()
  first = physics.grasp_state().position
  for other in (physics.copy(), pickle.loads(pickle.dumps(physics))):
    other.set_object_pose([0.2, 0.3, 0.05], 0.0)
    other.forward()
    assert other.grasp_state().position == pytest.approx([0.2, 0.3, 0.05], abs=1e-12)
    assert physics.grasp_state().position == first


def test_pad_contacts_find_each_pad_and_the_deepest_penetration():
  from cx4_suite import suite  # pylint: disable=import-outside-toplevel
  env = suite.load('cx4', 'pick_place_friction', task_kwargs={'random': 0})
  env.reset()
  physics, target = env.physics, env.physics.object_ids().geom
  touched = set()
  for _ in range(400):
    env.step(np.zeros(0))
    pads = {pad: [-float(c.dist) for c in physics.data.contact
                  if pad in c.geom and target in c.geom] for pad in physics.finger_geom_ids}
    left, right, depth = physics.pad_contacts()
    assert (left, right) == tuple(bool(pads[pad]) for pad in physics.finger_geom_ids)
    assert (left, right) == physics.finger_contacts()
    assert depth == max([0.0] + pads[physics.finger_geom_ids[0]]
                        + pads[physics.finger_geom_ids[1]])
    touched.add((left, right))
  assert (True, True) in touched and (False, False) in touched


def _model_bytes(physics):
  """The compiled model as MuJoCo saves it (MJB), every array of it."""
  size = mujoco.mj_sizeModel(physics.model.ptr)
  buffer = np.empty(size, dtype=np.uint8)
  mujoco.mj_saveModel(physics.model.ptr, None, buffer)
  return buffer.tobytes()


def test_a_scene_built_again_is_the_scene_compiled_anew_in_a_model_of_its_own():
  scene = (composers.set_object_mass(0.137), composers.add_object('red', 0.01, (0.2, 0.35)))
  first, second = physics_lib.build_physics(scene), physics_lib.build_physics(list(scene))
  root = composers.compose(model.load_scene(), scene)
  fresh = physics_lib.Physics.from_xml_string(root.to_xml_string(), root.get_assets())
  assert _model_bytes(first) == _model_bytes(second) == _model_bytes(fresh)
  assert first.model.ptr is not second.model.ptr
  second.model.geom_size[second.object_ids('red').geom, 0] = 0.02
  assert first.object_half_size('red') == 0.01
  assert physics_lib.build_physics(scene).object_half_size('red') == 0.01


def test_the_compiled_scenes_kept_are_the_latest_built_and_no_more_than_64(monkeypatch):
  monkeypatch.setattr(physics_lib, '_COMPILED', collections.OrderedDict())
  base = physics_lib._compile(())  # pylint: disable=protected-access
  compiled = []  # each scene compiled, all given the base scene's model: only keys matter here
  monkeypatch.setattr(physics_lib, '_compile', lambda scene: compiled.append(scene) or base)
  masses = [0.05 + 0.001 * index for index in range(65)]
  for mass in masses:
    physics_lib.build_physics([composers.set_object_mass(mass)])
  assert physics_lib.COMPILED_SCENES == 64 and len(physics_lib._COMPILED) == 64  # pylint: disable=protected-access
  physics_lib.build_physics([composers.set_object_mass(masses[-1])])
  physics_lib.build_physics([composers.set_object_mass(masses[1])])
  assert len(compiled) == 65  # both kept: no compile again
  physics_lib.build_physics([composers.set_object_mass(masses[0])])  # the first, dropped
  assert len(compiled) == 66


class _Unhashable(composers.Composer):
  """A composer value holding a list: built, never kept."""

  def __init__(self):  # pylint: disable=super-init-not-called
    object.__setattr__(self, 'masses', [0.2])

  def __hash__(self):
    raise TypeError('unhashable')

  def __call__(self, root):
    return composers.set_object_mass(self.masses[0])(root)


def test_a_scene_of_an_unhashable_composer_is_compiled_every_time(monkeypatch):
  compiled, compile_scene = [], physics_lib._compile  # pylint: disable=protected-access
  monkeypatch.setattr(physics_lib, '_compile',
                      lambda scene: compiled.append(scene) or compile_scene(scene))
  built = [physics_lib.build_physics([_Unhashable()]) for _ in range(2)]
  assert [physics.model.body_mass[physics.object_ids().body] for physics in built] == [
      pytest.approx(0.2)] * 2
  assert len(compiled) == 2


def test_a_scene_that_does_not_compile_is_refused_every_time_it_is_built():
  scene = [composers.add_object('red', 0.01, (0.2, 0.35)), composers.add_object('red', 0.01,
                                                                                 (0.3, 0.35))]
  for _ in range(2):
    with pytest.raises(errors.Cx4Error):
      physics_lib.build_physics(scene)


def test_a_scene_forgotten_is_compiled_again(monkeypatch):
  compiled, compile_scene = [], physics_lib._compile  # pylint: disable=protected-access
  monkeypatch.setattr(physics_lib, '_compile',
                      lambda scene: compiled.append(scene) or compile_scene(scene))
  scene = [composers.set_object_mass(0.1234)]
  physics_lib.forget_compiled_scenes()  # whatever this process built before
  physics_lib.build_physics(scene)
  physics_lib.build_physics(scene)
  assert len(compiled) == 1
  physics_lib.forget_compiled_scenes()
  physics_lib.build_physics(scene)
  assert compiled == [tuple(scene)] * 2


def test_threads_building_scenes_at_once_each_get_their_scene():
  masses = [0.3 + 0.001 * index for index in range(8)]
  scenes = [[composers.set_object_mass(mass)] for mass in masses] * 4
  with concurrent.futures.ThreadPoolExecutor(4) as pool:
    built = list(pool.map(physics_lib.build_physics, scenes))
  assert [float(physics.model.body_mass[physics.object_ids().body]) for physics in built] == (
      pytest.approx(masses * 4))
  assert len({id(physics.model.ptr) for physics in built}) == len(built)


def test_the_robot_targets_are_the_six_arm_servos_then_the_two_fingers_in_one_write():
  physics = physics_lib.build_physics()
  targets = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.011, 0.012]
  physics.set_robot_targets(targets)
  np.testing.assert_array_equal(physics.data.ctrl[physics.arm_actuator_ids], targets[:6])
  np.testing.assert_array_equal(physics.data.ctrl[physics.finger_actuator_ids], targets[6:])
  copy = pickle.loads(pickle.dumps(physics))
  copy.set_robot_targets([0.0] * 8)
  np.testing.assert_array_equal(physics.data.ctrl[physics.arm_actuator_ids], targets[:6])
  assert not copy.data.ctrl.any()
