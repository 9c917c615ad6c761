"""Composers validate their arguments when called and change exactly what they say."""

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import feasibility
from cx4_suite import model
from cx4_suite import physics as physics_lib


def test_chapter_composition_matches_21_5(chapter_physics):
  raw = chapter_physics.model.ptr
  np.testing.assert_allclose(raw.geom('object_geom').size, [0.0075] * 3)
  np.testing.assert_allclose(raw.body('target_object').pos, [0.18, 0.30, 0.0075])
  for joint in model.FINGER_JOINTS:
    np.testing.assert_allclose(raw.joint(joint).range, [0.0, 0.012])
  for actuator in model.FINGER_ACTUATORS:
    np.testing.assert_allclose(raw.actuator(actuator).ctrlrange, [0.0, 0.012])
  for actuator in model.ARM_ACTUATORS:
    assert raw.actuator(actuator).gainprm[0] == 3200


def test_set_arm_kp_keeps_the_servo_a_position_servo():
  raw = physics_lib.build_physics([composers.set_arm_kp(2500)]).model.ptr
  for i in range(6):
    assert raw.actuator_gainprm[i, 0] == 2500
    np.testing.assert_array_equal(raw.actuator_biasprm[i, :3], [0, -2500, -80])
  assert raw.actuator_gainprm[6, 0] == 200  # the fingers keep theirs


def test_servo_holds_its_target_after_a_kp_change():
  physics = physics_lib.build_physics([composers.set_arm_kp(5000)])
  target = np.array(model.START_POSE) + [0.1, -0.1, -0.1, 0.1, 0.1, 0.1]  # up, off the floor
  physics.data.qpos[:6] = model.START_POSE
  physics.set_arm_targets(target)
  physics.step(1500)
  np.testing.assert_allclose(physics.arm_joint_positions(), target, atol=1e-3)


def test_resized_object_rests_on_the_floor():
  physics = physics_lib.build_physics([composers.resize_object(0.03)])
  assert physics.object_half_size() == 0.03
  physics.step(500)
  assert physics.object_position()[2] == pytest.approx(0.03, abs=5e-4)


def test_place_object_and_goal():
  physics = physics_lib.build_physics([composers.place_object((0.2, 0.25)),
                                       composers.place_goal((0.25, 0.05, 0.0))])
  np.testing.assert_allclose(physics.object_position(), [0.2, 0.25, 0.02])
  np.testing.assert_allclose(physics.goal_position(), [0.25, 0.05, 0.0])


def test_composers_apply_in_order():
  physics = physics_lib.build_physics([composers.resize_object(0.01),
                                       composers.resize_object(0.015)])
  assert physics.object_half_size() == 0.015


def test_limit_finger_travel_narrows_the_widest_gap():
  physics = physics_lib.build_physics([composers.limit_finger_travel(0.012)])
  assert feasibility.check_grasp(physics).open_gap == pytest.approx(0.064)


@pytest.mark.parametrize('factory, value, message', [
    (composers.shrink_object, 0.0, r'object half-size .*\(0, 0.02\].*0.0'),
    (composers.shrink_object, 0.021, r'object half-size .*\(0, 0.02\]'),
    (composers.resize_object, -0.01, r'object half-size .*\(0, 0.05\]'),
    (composers.resize_object, float('nan'), 'object half-size'),
    (composers.limit_finger_travel, 0.031, r'finger travel .*\(0, 0.03\].*0.031'),
    (composers.limit_finger_travel, 0, 'finger travel'),
    (composers.set_arm_kp, -800, r'kp .*\(0, 50000\].*-800'),
    (composers.set_arm_kp, float('inf'), 'kp'),
    (composers.set_arm_kp, True, 'kp'),
    (composers.place_object, (0.1,), 'object position must be 2 numbers'),
    (composers.place_object, (0.1, float('nan')), 'object position must be finite'),
    (composers.place_object, (2.0, 0.0), r'object position must lie within \[-1.5, 1.5\]'),
    (composers.place_goal, (0.1, 0.2, -0.01), 'goal position must lie within'),
    (composers.place_goal, 'top', 'goal position must be 3 numbers'),
])
def test_bad_arguments_raise_when_the_factory_is_called(factory, value, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    factory(value)


def test_errors_are_value_errors():
  with pytest.raises(ValueError):
    composers.set_arm_kp(0)
