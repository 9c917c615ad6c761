"""The compiled model meets the facts the chapter and the design state."""

import math

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from cx4_suite import ik
from cx4_suite import model
from cx4_suite import physics as physics_lib
import conftest  # pylint: disable=wrong-import-order


def _names(raw, kind, count):
  return [mujoco.mj_id2name(raw, kind, i) for i in range(count)]


@pytest.fixture(params=['mujoco', 'mjcf'])
def raw_model(request):
  """The scene compiled by MuJoCo directly and through dm_control.mjcf, as the chapter does."""
  if request.param == 'mujoco':
    return mujoco.MjModel.from_xml_path(model.xml_path())
  return mjcf.Physics.from_mjcf_model(mjcf.from_path(model.xml_path())).model.ptr


def test_timestep_integrator_and_gravity(raw_model):
  assert raw_model.opt.timestep == 0.002
  assert raw_model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
  np.testing.assert_allclose(raw_model.opt.gravity, [0, 0, -9.81])


def test_joint_and_actuator_order(raw_model):
  joints = _names(raw_model, mujoco.mjtObj.mjOBJ_JOINT, raw_model.njnt)
  assert joints[:8] == list(model.ARM_JOINTS + model.FINGER_JOINTS)
  assert raw_model.jnt_qposadr[:8].tolist() == list(range(8))
  assert raw_model.jnt_type[8] == mujoco.mjtJoint.mjJNT_FREE
  assert raw_model.nq == 15
  actuators = _names(raw_model, mujoco.mjtObj.mjOBJ_ACTUATOR, raw_model.nu)
  assert actuators == list(model.ARM_ACTUATORS + model.FINGER_ACTUATORS)


def test_arm_servos_and_ranges(raw_model):
  for i in range(6):
    assert raw_model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE
    low, high = raw_model.jnt_range[i]
    assert -math.pi - 1e-4 <= low < 0 < high <= math.pi + 1e-4
    np.testing.assert_array_equal(raw_model.actuator_ctrlrange[i], raw_model.jnt_range[i])
    assert raw_model.actuator_gainprm[i, 0] == 800
    np.testing.assert_array_equal(raw_model.actuator_biasprm[i, :3], [0, -800, -80])
    assert raw_model.dof_armature[i] > 0 and raw_model.dof_damping[i] > 0
    assert raw_model.jnt_actgravcomp[i]


def test_finger_joints_and_actuators(raw_model):
  for i in (6, 7):
    assert raw_model.jnt_type[i] == mujoco.mjtJoint.mjJNT_SLIDE
    np.testing.assert_array_equal(raw_model.jnt_range[i], [0.0, 0.03])
    np.testing.assert_array_equal(raw_model.actuator_ctrlrange[i], [0.0, 0.03])


def test_bodies_have_plausible_explicit_mass(base_physics):
  raw = base_physics.model.ptr
  arm_bodies = ['link1', 'link2', 'link3', 'link4', 'link5', 'link6', 'gripper_mount']
  masses = [raw.body(name).mass[0] for name in arm_bodies]
  assert all(0.1 <= m <= 5.0 for m in masses)
  assert masses[0] == max(masses)  # the shoulder carries the motors
  assert 2.0 < sum(masses) < 10.0
  for name in arm_bodies:
    inertia = raw.body(name).inertia
    assert np.all(inertia > 0) and inertia.max() < 0.05


def test_zero_pose_stretches_along_minus_x_with_fingers_along_z(base_physics):
  data = base_physics.data
  data.qpos[:8] = 0.0
  base_physics.forward()
  base = data.xpos[base_physics.model.ptr.body('link2').id]
  tip = base_physics.end_effector_position()
  reach = base[0] - tip[0]
  assert 0.5 <= reach <= 0.62
  np.testing.assert_allclose(tip[1:], base[1:], atol=1e-9)
  np.testing.assert_allclose(base_physics.tool_axis(), [-1, 0, 0], atol=1e-9)
  left, right = (data.xpos[i] for i in base_physics.finger_body_ids)
  np.testing.assert_allclose((left - right)[:2], 0.0, atol=1e-12)
  assert left[2] - right[2] > 0.05


def test_chapter_start_pose_points_the_tool_straight_down(base_physics):
  assert sum(conftest.HOME_POSE[i] for i in (1, 2, 4)) == pytest.approx(math.pi / 2, abs=1e-3)
  base_physics.data.qpos[:6] = conftest.HOME_POSE
  base_physics.forward()
  np.testing.assert_allclose(base_physics.tool_axis(), [0, 0, -1], atol=1e-3)
  assert base_physics.end_effector_position()[2] > 0.05  # above the floor


def test_home_keyframe_is_the_chapter_start_pose_under_both_loaders(base_physics):
  np.testing.assert_array_equal(base_physics.home_arm_pose(), conftest.HOME_POSE)
  raw = mujoco.MjModel.from_xml_path(model.xml_path())
  key = raw.key(model.HOME_KEY)
  np.testing.assert_array_equal(key.qpos[:6], conftest.HOME_POSE)
  np.testing.assert_array_equal(key.ctrl[:6], conftest.HOME_POSE)
  # Only the robot's eight values are listed: the object's come from its body.
  np.testing.assert_array_equal(key.qpos[8:11], raw.body('target_object').pos)


def test_facts_are_read_from_the_compiled_model(base_physics):
  raw = base_physics.model.ptr
  weld = base_physics.object_ids().weld
  assert mujoco.mj_id2name(raw, mujoco.mjtObj.mjOBJ_EQUALITY, weld) == model.WELD
  assert raw.eq_type[weld] == mujoco.mjtEq.mjEQ_WELD
  assert [mujoco.mj_id2name(raw, mujoco.mjtObj.mjOBJ_BODY, body)
          for body in (raw.eq_obj1id[weld], raw.eq_obj2id[weld])] == [
              model.OBJECT_BODY, model.GRIPPER_BODY]
  assert base_physics.pad_half_thickness == raw.geom('left_finger_geom').size[2] == 0.006
  assert model.finger_travel_max() == raw.joint('joint_left_finger').range[1] == 0.03
  assert model.default_object_half() == raw.geom('object_geom').size[0] == 0.02


@pytest.mark.parametrize('opening', [0.0, 0.01, 0.02, 0.03])
def test_gap_measured_like_the_chapter(raw_model, opening):
  """abs(z_left - z_right) - 2 * 0.006 at the zero pose: 0.040 m + 2 g, growing with g."""
  data = mujoco.MjData(raw_model)
  data.qpos[6] = data.qpos[7] = opening
  mujoco.mj_forward(raw_model, data)
  left, right = raw_model.body('left_finger').id, raw_model.body('right_finger').id
  gap = abs(data.xpos[left][2] - data.xpos[right][2]) - 2 * 0.006
  assert gap == pytest.approx(0.040 + 2 * opening, abs=1e-9)


def test_object_goal_and_weld(raw_model):
  obj = raw_model.body('target_object')
  geom = raw_model.geom('object_geom')
  assert geom.type == mujoco.mjtGeom.mjGEOM_BOX
  np.testing.assert_allclose(geom.size, [0.02] * 3)
  assert obj.pos[2] == pytest.approx(0.02)  # resting on the floor
  assert raw_model.site('object_center').bodyid == obj.id
  goal = raw_model.site('goal_position')
  assert goal.bodyid == 0
  assert np.linalg.norm(goal.pos[:2] - obj.pos[:2]) == pytest.approx(0.3, abs=0.02)
  assert raw_model.neq == 1
  assert raw_model.eq_type[0] == mujoco.mjtEq.mjEQ_WELD
  assert raw_model.eq_obj1id[0] == obj.id
  assert raw_model.eq_obj2id[0] == raw_model.body('gripper_mount').id
  assert not raw_model.eq_active0[0]


def test_cameras_and_reward_materials(raw_model):
  cameras = _names(raw_model, mujoco.mjtObj.mjOBJ_CAMERA, raw_model.ncam)
  assert {'front', 'side', 'top', 'gripper'} <= set(cameras)
  materials = set(_names(raw_model, mujoco.mjtObj.mjOBJ_MATERIAL, raw_model.nmat))
  for name in ('self', 'effector', 'target'):
    assert {name, name + '_default', name + '_highlight'} <= materials
  assert raw_model.vis.quality.shadowsize == 1024


@pytest.mark.parametrize('composition', ['base', 'chapter'])
def test_object_and_goal_reachable_top_down(base_physics, chapter_physics, composition):
  physics = base_physics if composition == 'base' else chapter_physics
  solver = ik.arm_solver(physics)
  grasp_height = 0.015
  for point in (physics.object_position() + [0, 0, grasp_height],
                physics.goal_position() + [0, 0, physics.object_half_size() + grasp_height]):
    result = solver.solve(conftest.HOME_POSE, point, model.TOP_DOWN_AXIS)
    assert result.converged, result


def test_gravity_is_compensated_at_rest(base_physics):
  """With the servos holding the start pose, the arm does not sag over 2 s."""
  base_physics.data.qpos[:6] = conftest.HOME_POSE
  base_physics.data.ctrl[:6] = conftest.HOME_POSE
  base_physics.forward()
  start = base_physics.end_effector_position()
  base_physics.step(1000)
  assert np.linalg.norm(base_physics.end_effector_position() - start) < 1e-4


def test_editing_one_physics_leaves_another_alone():
  first, second = physics_lib.build_physics(), physics_lib.build_physics()
  first.model.eq_data[0, 3:6] = 1.0
  first.data.eq_active[0] = 1
  assert not np.any(second.model.eq_data[0, 3:6] == 1.0)
  assert not second.data.eq_active[0]


def test_base_axis_constant_matches_the_model(base_physics):
  np.testing.assert_allclose(base_physics.model.ptr.body('base_link').pos[:2], model.BASE_XY)
  np.testing.assert_allclose(model.workspace_point(0.3, 0.0, 0.1), [0.18, 0.15, 0.1])


def test_scene_facts_agree_with_the_compiled_model(raw_model):
  arm = [raw_model.actuator(name).id for name in model.ARM_ACTUATORS]
  np.testing.assert_array_equal(raw_model.actuator_gainprm[arm, 0], model.ARM_KP)
  np.testing.assert_array_equal(raw_model.actuator_biasprm[arm, 1], -model.ARM_KP)
  fingers = [raw_model.actuator(name).id for name in model.FINGER_ACTUATORS]
  assert model.FINGER_KP == 200.0
  np.testing.assert_array_equal(raw_model.actuator_gainprm[fingers, 0], model.FINGER_KP)
  for pad in model.FINGER_GEOMS:
    np.testing.assert_array_equal(raw_model.geom(pad).friction, model.PAD_FRICTION)
    assert raw_model.geom(pad).condim == model.PAD_CONDIM
  assert model.PAD_FRICTION == (1.0, 0.005, 0.0001) and model.PAD_CONDIM == 3
  geom = raw_model.geom(model.OBJECT_GEOM)
  np.testing.assert_array_equal(geom.friction, model.OBJECT_FRICTION)
  assert geom.condim == model.OBJECT_CONDIM
  volume = np.prod(2 * geom.size)
  assert raw_model.body(model.OBJECT_BODY).mass[0] == pytest.approx(model.OBJECT_DENSITY * volume)
  np.testing.assert_array_equal(raw_model.site(model.GOAL_SITE).pos[:2], model.GOAL_XY)
  np.testing.assert_array_equal(raw_model.geom(model.FLOOR_GEOM).size[:2],
                                [model.FLOOR_HALF_EXTENT] * 2)


def test_a_value_missing_on_an_element_comes_from_its_default_classes():
  root = model.load_scene()
  pad = root.find('geom', model.FINGER_GEOMS[0])
  assert pad.friction is None
  np.testing.assert_array_equal(model.inherited_value(pad, 'friction'), [1.0, 0.005, 0.0001])
  servo = root.find('actuator', model.ARM_ACTUATORS[5])
  assert servo.kp is None and servo.dclass.position.kp is None  # the class above sets it
  assert model.inherited_value(servo, 'kp') == 800.0
  root.find('default', 'cx4').position.kp = 1234.0
  assert model.inherited_value(servo, 'kp') == 1234.0
  servo.kp = 55.0
  assert model.inherited_value(servo, 'kp') == 55.0


def test_dm_control_style_model_and_assets_compile_to_the_scene():
  xml, assets = model.get_model_and_assets()
  physics = physics_lib.Physics.from_xml_string(xml, assets)
  assert physics.model.ptr.nq == 15
  np.testing.assert_allclose(physics.object_position(), [0.18, 0.30, 0.02])


def test_finger_accessors_follow_the_finger_joints(base_physics):
  base_physics.data.qpos[6:8] = [0.004, 0.010]
  base_physics.forward()
  np.testing.assert_allclose(base_physics.joint_positions()[6:8], [0.004, 0.010])
  assert base_physics.finger_opening() == pytest.approx(0.007)
  assert base_physics.finger_gap() == pytest.approx(0.040 + 0.014, abs=1e-9)
