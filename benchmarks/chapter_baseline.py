"""The chapter's own pick-and-place algorithm (21.5), run on our model as a speed baseline.

A faithful transcription of the chapter's controller: IK on a fresh `MjData`
per call with a full `mj_forward` per iteration (up to 300), position-only,
started from the measured joints; dwells hold by `ctrl = qpos`; a hand-rolled
trapezoid. Only the model differs: it is ours, with the chapter's 21.5 composition.
"""

import mujoco
import numpy as np

from cx4_suite import composers
from cx4_suite import physics as physics_lib

DT = 0.02  # s, control period
STEPS_PER_CONTROL = 10
SETTLE_STEPS = 150
MAX_STEPS = 1500
CHAPTER_START = (0.0, 0.52, 0.26, 0.0, 0.79, 0.0)  # rad, the chapter's d.qpos[:6]


def smoothstep(x):
  x = np.clip(x, 0.0, 1.0)
  return x * x * (3.0 - 2.0 * x)


def trapezoid(distance, v_max, a_max):
  """The chapter's trap_profile: (duration, parameters)."""
  t_acc = v_max / a_max
  d_acc = 0.5 * a_max * t_acc ** 2
  if 2 * d_acc <= distance:
    d_cruise = distance - 2 * d_acc
    return 2 * t_acc + d_cruise / v_max, ('trap', t_acc, d_cruise / v_max, v_max, d_acc, a_max)
  t_acc = np.sqrt(distance / a_max)
  return 2 * t_acc, ('tri', t_acc, 0.5 * distance)


def trapezoid_fraction(t, profile, distance):
  """The chapter's trap_frac."""
  if profile[0] == 'trap':
    _, t_acc, t_cruise, v, d_acc, a = profile
    if t <= t_acc:
      s = 0.5 * a * t * t
    elif t <= t_acc + t_cruise:
      s = d_acc + v * (t - t_acc)
    else:
      td = t - t_acc - t_cruise
      s = d_acc + v * t_cruise + (v * td - 0.5 * a * td * td)
  else:
    _, t_acc, d_acc = profile
    a = distance / (t_acc ** 2)
    if t <= t_acc:
      s = 0.5 * a * t * t
    else:
      td = t - t_acc
      s = d_acc + (a * t_acc) * td - 0.5 * a * td * td
  return float(np.clip(s / distance, 0.0, 1.0))


class ChapterController:
  """The chapter's PickPlaceFSM and dls_ik, on one raw MjModel/MjData pair."""

  def __init__(self, m, d, v_max=0.07, lift_h=0.12, dwell_s=0.5, grip_s=0.6,
               object_half=0.0075, open_width=0.012):
    self.m, self.d = m, d
    self.ee = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, 'end_effector')
    self.oc = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, 'object_center')
    self.obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, 'target_object')
    self.gp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, 'gripper_mount')
    self.goal_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, 'goal_position')
    self.lo = np.array([m.jnt_range[m.jnt_dofadr[i]][0] for i in range(6)])
    self.hi = np.array([m.jnt_range[m.jnt_dofadr[i]][1] for i in range(6)])
    self.v_max, self.a_max, self.lift_h = v_max, 0.9, lift_h
    self.dwell_n, self.grip_n = int(dwell_s / DT), int(grip_s / DT)
    self.object_half, self.open_width = object_half, open_width
    self.state, self.traj, self.tri, self.dwell_i, self.grip_i = 'APPROACH', None, 0, 0, 0
    self.ik_calls = 0

  def dls_ik(self, q_cur, target, n=300, lam=0.02, step=0.6):
    m = self.m
    self.ik_calls += 1
    d = mujoco.MjData(m)
    d.qpos[:6] = q_cur
    mujoco.mj_forward(m, d)
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    centers = (self.lo + self.hi) / 2.0
    for _ in range(n):
      err = target - d.site_xpos[self.ee]
      if np.linalg.norm(err) < 1e-4:
        break
      mujoco.mj_jacSite(m, d, jacp, jacr, self.ee)
      jac = jacp[:, :6].copy()
      damped = jac @ jac.T + lam ** 2 * np.eye(3)
      dq = jac.T @ np.linalg.solve(damped, err) * step
      bias = 0.01 * (centers - d.qpos[:6])
      for i in range(6):
        span = self.hi[i] - self.lo[i]
        qn = (d.qpos[i] - self.lo[i]) / span
        if qn < 0.15:
          bias[i] += 0.3 * ((0.15 - qn) / 0.15) ** 2
        elif qn > 0.85:
          bias[i] -= 0.3 * ((0.85 - qn) / 0.15) ** 2
      dq += (np.eye(6) - jac.T @ np.linalg.solve(damped, jac)) @ bias
      q_new = d.qpos[:6] + dq
      if not np.all(np.isfinite(q_new)):
        break
      d.qpos[:6] = np.clip(q_new, self.lo, self.hi)
      mujoco.mj_forward(m, d)
    return d.qpos[:6].copy()

  def _plan(self, target):
    p0 = self.d.site_xpos[self.ee].copy()
    dist = np.linalg.norm(target - p0)
    if dist < 1e-5:
      self.traj = None
      return
    self.duration, self.profile = trapezoid(dist, self.v_max, self.a_max)
    self.p0, self.p1 = p0, target.copy()
    self.tri = 0
    self.traj = True

  def _exec(self):
    if self.traj is None:
      return True
    n_total = max(int(np.ceil(self.duration / DT)), 1)
    f = min(self.tri / n_total, 1.0)
    frac = trapezoid_fraction(f * self.duration, self.profile, np.linalg.norm(self.p1 - self.p0))
    self.d.ctrl[:6] = self.dls_ik(self.d.qpos[:6].copy(), self.p0 + (self.p1 - self.p0) * frac)
    self.tri += 1
    return self.tri >= n_total

  def _dwell(self):
    self.d.ctrl[:6] = self.d.qpos[:6]
    self.dwell_i += 1
    return self.dwell_i >= self.dwell_n

  def _weld(self):
    d, m = self.d, self.m
    r_o = d.xmat[self.obj].reshape(3, 3)
    rel = r_o.T @ (d.xpos[self.gp] - d.xpos[self.obj])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (r_o.T @ d.xmat[self.gp].reshape(3, 3)).flatten())
    m.eq_data[0][3:10] = np.concatenate([rel, quat])
    m.eq_data[0][10] = 1.0
    d.eq_active[0] = 1

  def step(self):  # pylint: disable=too-many-branches
    """Advances the chapter's state machine by one control step; returns its state.

    One function of one branch a state, as the chapter writes its machine: this is the
    chapter's algorithm transcribed to compare against, so it keeps the chapter's shape.
    """
    d = self.d
    obj = d.site_xpos[self.oc].copy()
    goal = self.m.site_pos[self.goal_site].copy()
    up = np.array([0.0, 0.0, 1.0])
    if self.state == 'APPROACH':
      if self.traj is None:
        self._plan(obj + 0.055 * up)
      if self._exec():
        self.state, self.traj, self.dwell_i = 'DWELL_A', None, 0
    elif self.state == 'DWELL_A':
      if self._dwell():
        self._plan(obj + 0.015 * up)
        self.state = 'DESCEND'
    elif self.state == 'DESCEND':
      if self._exec():
        self.state, self.traj, self.dwell_i = 'DWELL_B', None, 0
    elif self.state == 'DWELL_B':
      if self._dwell():
        self.state, self.grip_i = 'GRASP', 0
    elif self.state == 'GRASP':
      f = (self.grip_i + 1) / self.grip_n
      d.ctrl[6:8] = self.open_width * (1.0 - smoothstep(f))
      d.ctrl[:6] = d.qpos[:6]
      self.grip_i += 1
      if f >= 1.0:
        self._weld()
        self.state, self.dwell_i = 'DWELL_C', 0
    elif self.state == 'DWELL_C':
      d.ctrl[6:8] = 0.0
      if self._dwell():
        self._plan(d.site_xpos[self.ee].copy() + self.lift_h * up)
        self.state = 'LIFT'
    elif self.state == 'LIFT':
      if self._exec():
        self.state, self.traj, self.dwell_i = 'DWELL_D', None, 0
    elif self.state == 'DWELL_D':
      if self._dwell():
        self._plan(goal + 0.12 * up)
        self.state = 'MOVE'
    elif self.state == 'MOVE':
      if self._exec():
        self.state, self.traj, self.dwell_i = 'DWELL_E', None, 0
    elif self.state == 'DWELL_E':
      if self._dwell():
        self._plan(goal + (self.object_half + 0.015) * up)
        self.state = 'PLACE'
    elif self.state == 'PLACE':
      if self._exec():
        self.state, self.dwell_i = 'DWELL_F', 0
    elif self.state == 'DWELL_F':
      if self._dwell():
        self.state, self.grip_i = 'RELEASE', 0
    elif self.state == 'RELEASE':
      f = (self.grip_i + 1) / self.grip_n
      if self.grip_i == 0:
        d.eq_active[0] = 0
      d.ctrl[6:8] = self.open_width * smoothstep(f)
      d.ctrl[:6] = d.qpos[:6]
      self.grip_i += 1
      if f >= 1.0:
        self.state = 'DONE'
    return self.state


def run_episode():
  """Runs the chapter's episode on our model; returns (control steps, final distance, success)."""
  physics = physics_lib.build_physics(composers.chapter_pick_place())
  m = physics.model.ptr
  d = mujoco.MjData(m)
  mujoco.mj_resetData(m, d)
  d.qpos[:6] = CHAPTER_START
  d.ctrl[:6] = d.qpos[:6]
  d.ctrl[6:8] = 0.0
  mujoco.mj_forward(m, d)
  controller = ChapterController(m, d)
  goal = m.site_pos[controller.goal_site].copy()
  steps = 0
  while controller.state != 'DONE' and steps < MAX_STEPS:
    controller.step()
    for _ in range(STEPS_PER_CONTROL):
      mujoco.mj_step(m, d)
    steps += 1
  for _ in range(SETTLE_STEPS):
    d.ctrl[6:8] = 0.0
    d.ctrl[:6] = d.qpos[:6]
    for _ in range(STEPS_PER_CONTROL):
      mujoco.mj_step(m, d)
  distance = float(np.linalg.norm(d.site_xpos[controller.oc] - goal))
  return steps + SETTLE_STEPS, distance, distance < 0.03, controller.ik_calls
