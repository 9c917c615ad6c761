"""What the benchmarks share: an episode's recorded physics, replayed through bare `mj_step`,
the policies they drive episodes with, and a stopwatch.

Times are CPU times of the measuring process (`timed`). An agent's episode is timed as
its `env.step` calls alone: its recorded actions replayed (`steps_of`), so the policy's own
cost (the joint expert's IK, a random policy's sampling) is not the environment's. An
episode's cost is read against its own physics: the same start state and every control
step's `ctrl` and `eq_active`, replayed through `mj_step` alone (`Replay.physics_only`),
and against dm_control's floor: the same replay through dm_control's `control.Environment`
with a task that only writes the recorded inputs and observes nothing (`floor_environment`).
"""

import collections
import os
import platform
import time

import mujoco
import numpy as np
from dm_control.rl import control

from cx4_suite import episodes
from cx4_suite.tasks import common

import machine_info

RANDOM_SEED = 0  # of the random policy, drawn anew from it every episode
SUBSTEPS = 10  # physics steps per control step


class RandomPolicy:
  """Uniform actions within the spec, the same ones every episode (reseeded at its start)."""

  def __init__(self, spec):
    self._spec = spec
    self._random = np.random.RandomState(RANDOM_SEED)

  def __call__(self, time_step):
    if time_step.first():
      self._random.seed(RANDOM_SEED)
    return self._random.uniform(self._spec.minimum, self._spec.maximum)


def make_policy(env, policy):
  """Returns the policy named `policy` ('expert', 'random' or None) for `env`."""
  if policy == 'expert':
    return episodes.expert_policy(env)
  if policy == 'random':
    return RandomPolicy(env.action_spec())
  return None


class Replay:
  """One episode's start state and every control step's ctrl and eq_active."""

  def __init__(self, env, policy):
    env.reset()
    raw_model, raw_data = env.physics.model.ptr, env.physics.data.ptr
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    self.start = np.empty(mujoco.mj_stateSize(raw_model, spec))
    mujoco.mj_getState(raw_model, raw_data, self.start, spec)
    self.inputs = []
    self.actions = []  # the policy's, each step (None: a scripted task's empty action)
    for time_step in episodes.steps(env, _recorded(policy, self.actions)):
      if not time_step.first():
        self.inputs.append((raw_data.ctrl.copy(), raw_data.eq_active.copy()))
    self.model = raw_model
    self.final_qpos = raw_data.qpos.copy()

  def physics_only(self):
    """Steps the recorded physics through bare `mj_step`; returns the final qpos."""
    data = mujoco.MjData(self.model)
    mujoco.mj_setState(self.model, data, self.start, mujoco.mjtState.mjSTATE_INTEGRATION)
    for ctrl, eq_active in self.inputs:
      data.ctrl[:] = ctrl
      data.eq_active[:] = eq_active
      mujoco.mj_step(self.model, data, SUBSTEPS)
    return data.qpos.copy()

  def gap(self):
    """The largest qpos difference between the replay's end and the episode's."""
    return float(np.abs(self.physics_only() - self.final_qpos).max())


class ReplayTask(control.Task):
  """A dm_control task that writes the recorded inputs and observes nothing."""

  def __init__(self, replay):
    self._replay = replay
    self._step = 0

  def initialize_episode(self, physics):
    mujoco.mj_setState(physics.model.ptr, physics.data.ptr, self._replay.start,
                       mujoco.mjtState.mjSTATE_INTEGRATION)
    self._step = 0

  def before_step(self, action, physics):
    ctrl, eq_active = self._replay.inputs[self._step]
    physics.data.ctrl[:] = ctrl
    physics.data.eq_active[:] = eq_active
    self._step += 1

  def get_observation(self, physics):
    return collections.OrderedDict()

  def get_reward(self, physics):
    return 0.0

  def get_termination(self, physics):
    return 0.0 if self._step == len(self._replay.inputs) else None

  def action_spec(self, physics):
    return common.NO_ACTION


def floor_environment(env, replay):
  """Returns a `control.Environment` replaying `replay` on a copy of `env`'s physics."""
  physics = env.physics.copy(share_model=True)
  return control.Environment(physics, ReplayTask(replay),
                             control_timestep=common.CONTROL_TIMESTEP)


def run_floor(env):
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(common.NO_ACTION.generate_value())
  return env.physics.data.qpos.copy()


def _recorded(policy, actions):
  """Returns `policy` (None: none), keeping each action it gives in `actions`."""
  if policy is None:
    return None

  def recording(time_step):
    action = policy(time_step)
    actions.append(np.array(action))
    return action

  return recording


def steps_of(env, actions):
  """Resets `env` and returns the function that steps it through `actions` (a recorded
  episode's: the same episode again, bit for bit): times of it are env.step's alone."""
  def steps():
    for action in actions:
      env.step(action)
  env.reset()
  return steps


def run(env, policy):
  """Runs one episode; returns its control steps."""
  return sum(1 for _ in episodes.steps(env, policy)) - 1


def timed(function):
  """Returns the CPU seconds this process spends in `function()`.

  CPU time, not wall time: the machines we measure on are shared, and a process that
  waits for a core would otherwise count the wait as its own cost.
  """
  start = time.process_time()
  function()
  return time.process_time() - start


def machine():
  """Returns the line that says where a run's figures came from."""
  return (f'machine: {machine_info.cpu_model()} ({platform.machine()}), {os.cpu_count()} cores,'
          f' Python {platform.python_version()}, MuJoCo {mujoco.__version__}, numpy'
          f' {np.__version__}')
