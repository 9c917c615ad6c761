"""The chapter's 21.4 gap check, measured on the compiled model."""

import re

import pytest

from cx4_suite import composers
from cx4_suite import feasibility
from cx4_suite import physics as physics_lib


@pytest.mark.parametrize('opening, gap', [(0.0, 0.040), (0.01, 0.060), (0.02, 0.080),
                                          (0.03, 0.100)])
def test_gap_grows_with_the_opening(base_physics, opening, gap):
  assert feasibility.finger_gap(base_physics, opening) == pytest.approx(gap, abs=1e-9)


def test_gap_does_not_depend_on_the_arm_pose(base_physics):
  base_physics.data.qpos[:6] = [0.4, 0.7, 0.3, 1.0, 0.5, -1.2]
  assert feasibility.finger_gap(base_physics, 0.01) == pytest.approx(0.060, abs=1e-9)


def test_default_cube_is_the_zero_margin_limit_case(base_physics):
  check = feasibility.check_grasp(base_physics)
  assert check.object_width == pytest.approx(0.040)
  assert check.closed_gap == pytest.approx(0.040)
  assert check.squeeze == pytest.approx(0.0, abs=1e-9)
  assert not check.friction_feasible
  assert 'zero squeeze margin' in check.verdict()
  assert 'object 40.0 mm, closed gap 40.0 mm' in check.verdict()


def test_chapter_small_cube_is_too_narrow_to_squeeze(chapter_physics):
  check = feasibility.check_grasp(chapter_physics)
  assert check.squeeze == pytest.approx(0.015 - 0.040)
  assert check.open_gap == pytest.approx(0.064)
  assert 'too narrow' in check.verdict()


def test_a_wider_cube_with_room_to_pass_is_feasible():
  physics = physics_lib.build_physics([composers.resize_object(0.0225),
                                       composers.limit_finger_travel(0.012)])
  check = feasibility.check_grasp(physics)
  assert check.friction_feasible and check.verdict().startswith('friction grasp feasible')
  assert check.squeeze == pytest.approx(0.005)
  assert check.clearance == pytest.approx(0.019)


@pytest.mark.parametrize('grasp, feasible', [('weld', True), ('friction', False)])
def test_a_grasp_mode_is_weld_or_friction(chapter_physics, grasp, feasible):
  check = feasibility.check_grasp(chapter_physics)
  assert check.feasible(grasp) is feasible
  with pytest.raises(KeyError, match='suction'):
    check.feasible('suction')


def test_a_cube_wider_than_the_open_fingers_is_rejected():
  physics = physics_lib.build_physics([composers.resize_object(0.031),
                                       composers.limit_finger_travel(0.01)])
  check = feasibility.check_grasp(physics)
  assert not check.feasible('weld') and not check.feasible('friction')
  assert re.search('too wide.*open gap 60.0 mm', check.verdict())
