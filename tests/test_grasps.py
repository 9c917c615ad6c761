"""The scene each grasp is made for: the chapter's cube and pads for a weld, pick_place_friction's
4.6 cm cube squeezed at its centre with stiffer fingers and grippier pads for friction."""

import pytest

from cx4_suite.tasks import grasps


def test_a_weld_carries_the_chapters_cube_with_the_xmls_pads():
  assert grasps.settings('weld') == dict(object_half=0.0075, grasp_height=0.015,
                                         finger_kp=200.0, friction=1.0)
  assert grasps.pad_contacts('weld') == dict(torsional_friction=0.005, condim=3)
  assert grasps.object_contacts('weld') == dict(friction=(1.0, 0.005, 0.0001), condim=3)


def test_a_friction_grasp_squeezes_a_4_6_cm_cube_at_its_centre():
  assert grasps.settings('friction') == dict(object_half=0.023, grasp_height=0.0,
                                             finger_kp=1000.0, friction=1.5)
  assert grasps.pad_contacts('friction') == dict(torsional_friction=0.02, condim=4)
  assert grasps.object_contacts('friction') == dict(friction=(1.5, 0.02, 0.0001), condim=4)
  assert grasps.FRICTION_SOLVER == dict(cone='elliptic', impratio=10.0)


@pytest.mark.parametrize('grasp, half', [('weld', 0.0075), ('friction', 0.023)])
def test_object_half_is_the_settings_half_size(grasp, half):
  assert grasps.object_half(grasp) == half


def test_settings_are_a_copy_a_caller_may_change():
  grasps.settings('friction')['object_half'] = 1.0
  assert grasps.object_half('friction') == 0.023
