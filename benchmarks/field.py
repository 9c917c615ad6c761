"""What the suites a researcher would pick instead cost over their own physics, measured alike.

    python benchmarks/field.py [--repeats 9] [--steps 200] [--only NAME ...]

Not part of CI, nor of `make benchmark`: most suites are not among our dependencies. Run it
in each environment that has some of them installed; every suite that cannot be imported
is skipped and named. BENCHMARKS.md says how the published table was made (which
environment held which suites, and their MuJoCo builds).

The method, the same for every suite: `--steps` control steps of a uniform random policy
(seeded: the same actions every repetition) from the same reset. First one recorded
episode: every call that advances the physics (`mujoco.mj_step`, and `mj_step2`, which
dm_control's legacy step makes) is caught with the inputs it was given (ctrl,
qfrc_applied, xfrc_applied, mocap poses, eq_active) and its number of steps. Then, in each
repetition and for every suite in turn, interleaved: the steps through the suite's own
`env.step` (the policy's sampling included, the reset not), and those recorded physics
steps replayed from the same start state through bare `mj_step`. The ratio is the median
over repetitions of each repetition's env.step CPU time over its replay's.
"""

import argparse
import os
import platform
import statistics
import sys
import time
import warnings

import numpy as np

import machine_info

SEED = 0
_INPUTS = ('ctrl', 'qfrc_applied', 'xfrc_applied', 'mocap_pos', 'mocap_quat', 'eq_active')


class Adapter:
  """One suite's environment behind one interface: reset, step, its raw MjModel and MjData,
  and its action bounds."""

  def __init__(self, env, reset, step, model_data, bounds):
    self.env = env
    self.reset = reset  # () -> None
    self.step = step  # (action) -> True while the episode goes on
    self.model_data = model_data  # () -> (mujoco.MjModel, mujoco.MjData)
    self.low, self.high = (np.asarray(b, dtype=float) for b in bounds)


def _dm_env(env):
  spec = env.action_spec()
  return Adapter(env, env.reset, lambda a: not env.step(a).last(),
                 lambda: (env.physics.model.ptr, env.physics.data.ptr),
                 (spec.minimum, spec.maximum))


def _gymnasium(env, model_data=None):
  def step(action):
    _, _, terminated, truncated, _ = env.step(action)
    return not (terminated or truncated)
  unwrapped = env.unwrapped
  return Adapter(env, lambda: env.reset(seed=SEED), step,
                 model_data or (lambda: (unwrapped.model, unwrapped.data)),
                 (env.action_space.low, env.action_space.high))


def dm_control_suite(domain, task):
  def make():
    from dm_control import suite  # pylint: disable=import-outside-toplevel
    return _dm_env(suite.load(domain, task, task_kwargs={'random': SEED}))
  return make


def dm_control_manipulation(name):
  def make():
    from dm_control import manipulation  # pylint: disable=import-outside-toplevel
    return _dm_env(manipulation.load(name, seed=SEED))
  return make


def gymnasium_env(name, robotics=False, **kwargs):
  def make():
    import gymnasium  # pylint: disable=import-outside-toplevel
    if robotics:
      import gymnasium_robotics  # pylint: disable=import-outside-toplevel
      gymnasium.register_envs(gymnasium_robotics)
    return _gymnasium(gymnasium.make(name, **kwargs))
  return make


def metaworld_env(name):
  def make():
    import gymnasium  # pylint: disable=import-outside-toplevel
    import metaworld  # pylint: disable=import-outside-toplevel,unused-import
    return _gymnasium(gymnasium.make('Meta-World/MT1', env_name=name, seed=SEED))
  return make


def robosuite_env(name, robot, controller):
  def make():
    import robosuite  # pylint: disable=import-outside-toplevel
    from robosuite.controllers import load_composite_controller_config  # pylint: disable=import-outside-toplevel
    config = load_composite_controller_config(controller='BASIC', robot=robot)
    assert config['body_parts']['right']['type'] == controller, config
    env = robosuite.make(name, robots=robot, controller_configs=config, has_renderer=False,
                         has_offscreen_renderer=False, use_camera_obs=False,
                         ignore_done=False, horizon=10 ** 6)
    np.random.seed(SEED)
    return Adapter(env, env.reset, lambda a: not env.step(a)[2],
                   lambda: (env.sim.model._model, env.sim.data._data),  # pylint: disable=protected-access
                   env.action_spec)
  return make


def cx4_env(action):
  def make():
    from cx4_suite import suite  # pylint: disable=import-outside-toplevel
    return _dm_env(suite.load('cx4', 'pick_place', task_kwargs={
        'controller': 'agent', 'action': action, 'random': SEED}))
  return make


SUITES = [
    ('dm_control reacher-easy', dm_control_suite('reacher', 'easy')),
    ('dm_control cartpole-swingup', dm_control_suite('cartpole', 'swingup')),
    ('dm_control manipulator-bring_ball', dm_control_suite('manipulator', 'bring_ball')),
    ('dm_control manipulation lift_brick', dm_control_manipulation('lift_brick_features')),
    ('dm_control manipulation stack_2_bricks',
     dm_control_manipulation('stack_2_bricks_features')),
    ('Gymnasium-Robotics FetchPickAndPlace', gymnasium_env('FetchPickAndPlace-v4', True)),
    ('Gymnasium-Robotics FetchPush', gymnasium_env('FetchPush-v4', True)),
    ('Gymnasium Pusher', gymnasium_env('Pusher-v5')),
    ('Gymnasium Reacher', gymnasium_env('Reacher-v5')),
    ('Meta-World pick-place', metaworld_env('pick-place-v3')),
    ('robosuite Lift (Panda, OSC_POSE)', robosuite_env('Lift', 'Panda', 'OSC_POSE')),
    ('cx4 pick_place joint', cx4_env('joint')),
    ('cx4 pick_place ee_delta', cx4_env('ee_delta')),
]


class Recording:
  """One episode's start state and every physics advance in it: (inputs, steps)."""

  def __init__(self, adapter, actions):
    import mujoco  # pylint: disable=import-outside-toplevel
    adapter.reset()
    model, data = adapter.model_data()
    self.model = model
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    self.start = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, self.start, spec)
    self.advances = []
    originals = mujoco.mj_step, mujoco.mj_step2

    def inputs(d):
      return tuple(getattr(d, name).copy() for name in _INPUTS)

    def step(m, d, nstep=1):
      if m is model:
        self.advances.append((inputs(d), nstep))
      return originals[0](m, d, nstep)

    def step2(m, d):
      if m is model:
        self.advances.append((inputs(d), 1))
      return originals[1](m, d)

    mujoco.mj_step, mujoco.mj_step2 = step, step2
    try:
      self.steps = run(adapter, actions)
    finally:
      mujoco.mj_step, mujoco.mj_step2 = originals
    self.final_qpos = data.qpos.copy()

  def replay(self):
    """Steps the recorded physics through bare `mj_step`; returns the final qpos."""
    import mujoco  # pylint: disable=import-outside-toplevel
    data = mujoco.MjData(self.model)
    mujoco.mj_setState(self.model, data, self.start, mujoco.mjtState.mjSTATE_INTEGRATION)
    targets = [getattr(data, name) for name in _INPUTS]
    for values, nstep in self.advances:
      for target, value in zip(targets, values):
        target[...] = value
      mujoco.mj_step(self.model, data, nstep)
    return data.qpos.copy()


def actions_for(adapter, steps):
  random = np.random.RandomState(SEED)
  return [random.uniform(adapter.low, adapter.high) for _ in range(steps)]


def run(adapter, actions):
  """Steps `adapter` through `actions` until the episode ends; returns the steps taken."""
  taken = 0
  for action in actions:
    taken += 1
    if not adapter.step(action):
      break
  return taken


def timed(function):
  start = time.process_time()
  function()
  return time.process_time() - start


def mujoco_build():
  import mujoco  # pylint: disable=import-outside-toplevel
  return mujoco.__version__


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=9)
  parser.add_argument('--steps', type=int, default=200)
  parser.add_argument('--only', nargs='*', help='suite names (substrings) to measure')
  args = parser.parse_args()
  warnings.simplefilter('ignore')
  setups, skipped = [], []
  for name, make in SUITES:
    if args.only and not any(part in name for part in args.only):
      continue
    try:
      adapter = make()
      actions = actions_for(adapter, args.steps)
      recording = Recording(adapter, actions)
    except ImportError as error:
      skipped.append((name, f'not installed ({error.name or error})'))
      continue
    except Exception as error:  # pylint: disable=broad-except
      skipped.append((name, f'{type(error).__name__}: {error}'))
      continue
    gap = float(np.abs(recording.replay() - recording.final_qpos).max())
    setups.append((name, adapter, actions, recording, gap))
  ratios = {name: [] for name, *_ in setups}
  for _ in range(args.repeats):
    for name, adapter, actions, recording, _ in setups:
      adapter.reset()
      episode = timed(lambda: run(adapter, actions))  # pylint: disable=cell-var-from-loop
      physics = timed(recording.replay)
      ratios[name].append(episode / physics)
  print(f'machine: {machine_info.cpu_model()}, {os.cpu_count()} cores,'
        f' Python {platform.python_version()}, MuJoCo {mujoco_build()}, numpy {np.__version__}')
  print(f'uniform random actions, {args.steps} control steps from one reset (fewer where the'
        f' episode ends); {args.repeats} interleaved repetitions, CPU time; env.step over a bare'
        ' mj_step replay of the same physics steps, median of the repetitions\' ratios')
  print(f'  {"suite":<40} {"steps":>5} {"mj_step":>8} {"ratio":>7} {"spread":>14} {"gap":>8}')
  for name, _, _, recording, gap in setups:
    values = ratios[name]
    substeps = sum(n for _, n in recording.advances)
    spread = f'{min(values):.2f}-{max(values):.2f}x'
    print(f'  {name:<40} {recording.steps:>5} {substeps:>8} {statistics.median(values):>6.2f}x'
          f' {spread:>14} {gap:>8.1g}')
  for name, reason in skipped:
    print(f'  {name:<40} skipped: {reason}')
  sys.stdout.flush()


if __name__ == '__main__':
  main()
