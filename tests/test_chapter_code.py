"""The chapter's own code runs against our model by name, unchanged in substance."""

import pathlib
import sys

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from cx4_suite import model

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / 'benchmarks'))
import chapter_baseline  # pylint: disable=wrong-import-position
import conftest  # pylint: disable=wrong-import-order


def test_chapter_21_5_model_edits_by_name():
  """The chapter's mjcf edits: shrink the object, limit the fingers, raise kp."""
  root = mjcf.from_path(model.xml_path())
  half = 0.0075
  root.find('geom', 'object_geom').size = [half] * 3
  root.find('body', 'target_object').pos = [0.18, 0.30, half]
  for name in ('joint_left_finger', 'joint_right_finger'):
    root.find('joint', name).range = [0.0, 0.012]
  for name in ('pos_gripper_left', 'pos_gripper_right'):
    root.find('actuator', name).ctrlrange = [0.0, 0.012]
  for name in (f'pos_j{i}' for i in range(1, 7)):
    root.find('actuator', name).kp = 3200
  m = mjcf.Physics.from_mjcf_model(root).model.ptr
  for kind, name in [(mujoco.mjtObj.mjOBJ_SITE, 'end_effector'),
                     (mujoco.mjtObj.mjOBJ_SITE, 'object_center'),
                     (mujoco.mjtObj.mjOBJ_BODY, 'target_object'),
                     (mujoco.mjtObj.mjOBJ_BODY, 'gripper_mount'),
                     (mujoco.mjtObj.mjOBJ_SITE, 'goal_position')]:
    assert mujoco.mj_name2id(m, kind, name) >= 0, name
  assert m.actuator_gainprm[0, 0] == 3200 and m.actuator_biasprm[0, 1] == -3200
  lo = np.array([m.jnt_range[m.jnt_dofadr[i]][0] for i in range(6)])
  hi = np.array([m.jnt_range[m.jnt_dofadr[i]][1] for i in range(6)])
  assert np.all(lo < conftest.HOME_POSE) and np.all(np.array(conftest.HOME_POSE) < hi)


def test_chapter_21_5_algorithm_completes_the_pick_and_place_on_our_model():
  steps, distance, success, ik_calls = chapter_baseline.run_episode()
  assert success and distance < 0.03
  assert 700 <= steps - chapter_baseline.SETTLE_STEPS <= 800
  assert ik_calls > 400


@pytest.mark.parametrize('distance, kind, duration', [(0.30, 'trap', 1.867),
                                                      (0.10, 'trap', 0.756),
                                                      (0.03, 'tri', 0.365)])
def test_chapter_trapezoid_matches_ours(distance, kind, duration):
  from cx4_suite import trajectory  # pylint: disable=import-outside-toplevel
  total, profile = chapter_baseline.trapezoid(distance, 0.18, 0.9)
  assert profile[0] == kind and total == pytest.approx(duration, abs=5e-4)
  ours = trajectory.trapezoid_profile(distance, 0.18, 0.9)
  assert ours.duration == pytest.approx(total, abs=1e-12)
  for t in np.linspace(0, total, 23):
    assert ours.sample(t)[0] == pytest.approx(
        chapter_baseline.trapezoid_fraction(t, profile, distance), abs=1e-12)
