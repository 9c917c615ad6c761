"""A point's velocity worked out from MuJoCo's cvel, against `mj_objectVelocity` itself."""

import mujoco
import numpy as np

from cx4_suite import physics as physics_lib
from cx4_suite import spatial


def test_the_tool_points_velocity_equals_mujocos_bit_for_bit_in_any_motion():
  physics = physics_lib.build_physics()
  raw_model, raw_data = physics.model.ptr, physics.data.ptr
  site = physics.end_effector_id
  body = raw_model.site_bodyid[site]
  root = raw_model.body_rootid[body]
  random, result, moving = np.random.RandomState(7), np.zeros(6), 0
  for _ in range(500):
    raw_data.qpos[physics.arm_qpos_adr] = random.uniform(-1.5, 1.5, 6)
    raw_data.qvel[:6] = random.normal(scale=2.0, size=6)
    mujoco.mj_forward(raw_model, raw_data)
    mujoco.mj_objectVelocity(raw_model, raw_data, mujoco.mjtObj.mjOBJ_SITE, site, result, 0)
    worked = spatial.point_velocity(raw_data.cvel[body].tolist(),
                                    raw_data.site_xpos[site].tolist(),
                                    raw_data.subtree_com[root].tolist())
    assert worked == result[3:].tolist()
    moving += np.linalg.norm(result[3:]) > 0.1
  assert moving > 450  # the tool moved, in every direction its joints turn it
