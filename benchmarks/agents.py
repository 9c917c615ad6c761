"""The agent pick-and-place in its two action modes, measured side by side in one run.

    .venv/bin/python benchmarks/agents.py [--repeats 7]    (run_benchmarks.py runs it too)

`pick_place` with `controller='agent'`, in `joint` mode and in `ee_delta` mode, driven by
its packaged expert and by a uniform random policy (seeded: the same actions every
repetition), as an agent in training drives it. `ee_delta` runs twice: with its
differential IK (one damped step a control step, `actions.IK_METHOD = 'differential'`)
and with the solve to convergence every step it had before ('converged'). Every
episode is timed against its own physics (its recorded controls replayed through bare
`mj_step`), all of them interleaved in each repetition so that a change in the machine's
load falls on all alike. An episode's time is its `env.step` calls' alone: the policy's
recorded actions are replayed (the same episode, bit for bit), so neither the joint
expert's own IK nor a random policy's sampling counts as the environment's. Each episode
is also set against dm_control's floor: its recorded inputs written by a task that observes
nothing, through dm_control's own `control.Environment` (`timing.floor_environment`),
what every task's hooks are paid on top of. The ratio episode / physics of each `ee_delta`
row is then set against the `joint` row's under the same policy; joint mode's step is then timed in its parts (each of the task's hooks and
the physics step, the least of the repetitions). Then, in one more episode of each
`ee_delta` row: the IK's iterations per control step and its CPU time per control step
(the episode's IK calls, recorded, replayed alone on a copy of the solver), how far the
servo targets leave the tool from the references (their forward kinematics against the
references, each step), and the tool itself (servo lag included).
"""

import argparse
import copy
import statistics
import time
from typing import NamedTuple

import mujoco
import numpy as np

from cx4_suite import model
from cx4_suite import suite
from cx4_suite.tasks import actions

import timing

TASK = 'pick_place'
POLICIES = ('random', 'expert')
IK_REPEATS = 15  # replays of an episode's IK calls alone
JOINT_GOAL = 1.4  # joint mode's episode at most this times its physics
EE_DELTA_GOAL = 1.15  # ee_delta's ratio at most this times joint mode's
# (label, action mode, ee_delta's IK method)
MODES = (('joint', 'joint', None), ('ee_delta', 'ee_delta', 'differential'),
         ('ee_delta converged (before)', 'ee_delta', 'converged'))


def load(mode, method):
  """Returns the agent pick_place in action mode `mode`, its IK `method` for ee_delta."""
  saved = actions.IK_METHOD
  if method is not None:
    actions.IK_METHOD = method
  try:
    env = suite.load('cx4', TASK, task_kwargs={'controller': 'agent', 'action': mode})
  finally:
    actions.IK_METHOD = saved
  assert method is None or env.task.actions.ik_method == method
  return env


class Row(NamedTuple):
  """One row of `timings`: medians over the repetitions."""
  label: str
  policy: str
  steps: int
  episode: float  # s, env.step's
  physics: float  # s, the replay through bare mj_step
  floor: float  # s, the replay through dm_control's loop (`timing.floor_environment`)
  ratio: float  # episode / physics
  floor_ratio: float  # floor / physics
  to_joint: float  # ratio / the joint row's, of the same policy
  gap: float  # m, the largest qpos difference of either replay's end from the episode's
  ratio_range: tuple  # (least, most) of the repetitions' own ratios
  to_joint_range: tuple  # (least, most) of the repetitions' own ratios to the joint row's


def timings(repeats, modes=MODES):
  """Returns a `Row` of each of `modes` under each policy: medians over `repeats`
  repetitions, each of which times every row (the joint row among them): an episode, its
  physics and its floor. The ratios are medians of each repetition's own ratio (over its
  physics, and over the joint row's ratio of the same policy and repetition), which a change
  in the machine's load between repetitions does not move."""
  setups = []
  for policy in POLICIES:
    for name, mode, method in modes:
      env = load(mode, method)
      replay = timing.Replay(env, timing.make_policy(env, policy))
      floor = timing.floor_environment(env, replay)
      floor_gap = float(np.abs(timing.run_floor(floor) - replay.final_qpos).max())
      setups.append((name, policy, env, replay, floor, max(replay.gap(), floor_gap)))
  times = [([], [], []) for _ in setups]
  for _ in range(repeats):
    for (_, _, env, replay, floor, _), (episode, physics, floored) in zip(setups, times):
      episode.append(timing.timed(timing.steps_of(env, replay.actions)))
      physics.append(timing.timed(replay.physics_only))
      floored.append(timing.timed(timing.steps_of(floor, [None] * len(replay.inputs))))
  ratios = [[e / p for e, p, _ in zip(*triple)] for triple in times]
  joint = {policy: ratios[i] for i, (name, policy, *_) in enumerate(setups) if name == 'joint'}
  rows = []
  for i, (name, policy, _, replay, _, gap) in enumerate(setups):
    to_joint = [r / j for r, j in zip(ratios[i], joint[policy])]
    rows.append(Row(name, policy, len(replay.inputs), *(statistics.median(t) for t in times[i]),
                    statistics.median(ratios[i]),
                    statistics.median(f / p for _, p, f in zip(*times[i])),
                    statistics.median(to_joint), gap, (min(ratios[i]), max(ratios[i])),
                    (min(to_joint), max(to_joint))))
  return rows


PARTS = ('before_step', 'physics step', 'after_step', 'get_reward', 'get_observation',
         'get_termination')


def parts(policy, repeats):
  """Returns {part: us per step} of joint mode's step under `policy`, the smallest of
  `repeats` episodes (the recorded actions replayed): each of the task's hooks and the
  physics step timed on its own, in wall time (`time.perf_counter`: the CPU-time clock's
  own call costs about a microsecond, a part's size), its cost (about 0.1 us) in each."""
  env = load('joint', None)
  replay = timing.Replay(env, timing.make_policy(env, policy))
  task, physics = env.task, env.physics
  spent = dict.fromkeys(PARTS, 0.0)

  def timed_part(part, function):
    clock = time.perf_counter

    def wrapped(*args):
      start = clock()
      result = function(*args)
      spent[part] += clock() - start
      return result

    return wrapped

  for part in PARTS:
    owner, name = (physics, 'step') if part == 'physics step' else (task, part)
    setattr(owner, name, timed_part(part, getattr(owner, name)))
  best = dict.fromkeys(PARTS, float('inf'))
  for _ in range(repeats):
    for part in PARTS:
      spent[part] = 0.0
    timing.steps_of(env, replay.actions)()
    for part in PARTS:
      best[part] = min(best[part], spent[part] / len(replay.actions) * 1e6)
  return best


class _Recorder:
  """Wraps an ee_delta action mode's solver: records every call (its name and arguments,
  after the episode's reset) and counts the iterations."""

  NAMES = ('reset', 'step', 'solve', 'settle')

  def __init__(self, solver, method):
    self.calls = []
    self.iterations = 0
    for name in self.NAMES:
      if hasattr(solver, name):
        setattr(solver, name, self._wrap(solver, name, method))

  def _wrap(self, solver, name, method):
    call = getattr(solver, name)

    def wrapped(*args):
      result = call(*args)
      if name == 'reset':
        self.calls.clear()
        self.iterations = 0
      self.calls.append((name, tuple(np.array(a) if isinstance(a, np.ndarray) else a
                                     for a in args)))
      if name == 'step':
        self.iterations += int(solver.stepped)
      elif name == 'solve':
        self.iterations += result.iterations
      return result

    return wrapped


def replayed_ik(env, calls, repeats):
  """Returns the median CPU seconds of the IK's `calls` (one episode's, recorded) replayed
  alone on a fresh copy of its solver, over `repeats` runs."""
  seconds = []
  for _ in range(repeats):
    solver = copy.deepcopy(env.task.actions.solver)
    bound = [(getattr(solver, name), args) for name, args in calls]
    seconds.append(timing.timed(lambda: [call(*args) for call, args in bound]))  # pylint: disable=cell-var-from-loop
  return statistics.median(seconds)


def ik_and_tracking(policy, method):
  """Returns the IK's cost and the tracking of one ee_delta episode (a dict)."""
  env = load('ee_delta', method)
  act = timing.make_policy(env, policy)
  fresh = copy.deepcopy(env)  # its solver not yet wrapped
  counter = _Recorder(env.task.actions.solver, method)
  physics = env.physics
  data = mujoco.MjData(physics.model.ptr)
  site = physics.end_effector_id
  targets, axes, tool = [], [], []
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(act(time_step))
    mode = env.task.actions
    reference = np.array(mode.reference)
    data.qpos[:6] = physics.data.ctrl[:6]
    mujoco.mj_kinematics(physics.model.ptr, data)
    matrix = data.site_xmat[site].reshape(3, 3)
    targets.append(np.linalg.norm(data.site_xpos[site] - reference))
    axes.append(max(np.linalg.norm(np.cross(-matrix[:, 0], model.TOP_DOWN_AXIS)),
                    np.linalg.norm(np.cross(matrix[:, 2], mode.finger_reference))))
    tool.append(np.linalg.norm(physics.end_effector_position() - reference))
  steps = len(targets)
  return {'steps': steps, 'iterations': counter.iterations / steps,
          'us': replayed_ik(fresh, counter.calls, IK_REPEATS) / steps * 1e6, 'targets': (np.mean(targets), np.max(targets)),
          'axis': np.max(axes), 'tool': (np.mean(tool), np.max(tool)),
          'success': bool(env.task.episode_metrics(physics)['success'])}


def report(repeats):
  """Prints the section; returns its timing rows."""
  rows = timings(repeats)
  print(f'agent {TASK}, the two action modes: {repeats} interleaved repetitions, CPU time of'
        ' env.step alone (the recorded actions replayed); each episode against its own physics'
        ' (replayed within the printed gap), the medians of the times and of each'
        ' repetition\'s ratios')
  print(f'  {"mode":<28} {"policy":<7} {"steps":>5} {"episode":>9} {"physics":>9}'
        f' {"floor":>9} {"episode/physics":>16} {"floor/physics":>14} {"vs joint":>9}'
        f' {"gap":>8}   goal')
  for row in rows:
    goal = ''
    if row.label == 'joint':
      goal = f'<= {JOINT_GOAL:g}x physics: {"met" if row.ratio <= JOINT_GOAL else "NOT met"}'
    elif row.label == 'ee_delta':
      goal = (f'<= {EE_DELTA_GOAL:g}x joint\'s: '
              f'{"met" if row.to_joint <= EE_DELTA_GOAL else "NOT met"}')
    print(f'  {row.label:<28} {row.policy:<7} {row.steps:>5} {row.episode * 1000:>7.1f}ms'
          f' {row.physics * 1000:>7.1f}ms {row.floor * 1000:>7.1f}ms {row.ratio:>15.2f}x'
          f' {row.floor_ratio:>13.2f}x {row.to_joint:>8.2f}x {row.gap:>8.1g}   {goal}')
  print(f'  joint mode\'s step in parts: us per control step (wall time), the least of'
        f' {repeats} episodes (the recorded actions replayed), each part timed on its own')
  print(f'  {"policy":<8}' + ''.join(f' {part:>16}' for part in PARTS))
  for policy in POLICIES:
    costs = parts(policy, repeats)
    print(f'  {policy:<8}' + ''.join(f' {costs[part]:>16.1f}' for part in PARTS))
  print('  ee_delta\'s IK and tracking, one more episode each: iterations per control step,'
        f' the IK\'s CPU time per control step (the episode\'s IK calls replayed alone, median'
        f' of {IK_REPEATS}); the servo targets\' tool point from the reference (their forward'
        ' kinematics, each step), their axes\' largest error |axis x target|, and the tool'
        ' itself from the reference')
  print(f'  {"ik":<12} {"policy":<7} {"steps":>5} {"iter/step":>9} {"us/step":>8}'
        f' {"targets mean":>13} {"max":>9} {"axis max":>9} {"tool mean":>10} {"max":>9}'
        f' {"success":>8}')
  for policy in POLICIES:
    for method in actions.IK_METHODS:
      row = ik_and_tracking(policy, method)
      print(f'  {method:<12} {policy:<7} {row["steps"]:>5} {row["iterations"]:>9.2f}'
            f' {row["us"]:>8.1f} {row["targets"][0] * 1000:>10.3f} mm {row["targets"][1] * 1000:>6.3f} mm'
            f' {row["axis"]:>9.2e} {row["tool"][0] * 1000:>7.3f} mm {row["tool"][1] * 1000:>6.3f} mm'
            f' {str(row["success"]):>8}')
  return rows


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=7)
  print(timing.machine())
  report(parser.parse_args().repeats)


if __name__ == '__main__':
  main()
