"""Where the time goes in a scripted pick_place, measured side by side in one run.

    .venv/bin/python benchmarks/run_benchmarks.py [--repeats 5]    (or: make benchmark)

1. physics only: one scripted pick_place episode's `mj_step` calls, replaying its
   recorded controls and weld switches with no controller;
2. one scripted pick_place episode through `suite.load` and `env.step`;
3. the chapter's own algorithm on the same model (benchmarks/chapter_baseline.py);
4. IK alone, timed per call over one episode, and its iterations;
5. a sweep of 8 `track` runs on 1 and on 2 local workers;
6. memory: one environment's resident set, and its growth over many episodes.
Each timing is repeated; medians are printed with the ratios between them.
"""

import argparse
import importlib
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import time
import tracemalloc

import mujoco
import numpy as np

from cx4_suite import episodes
from cx4_suite import suite
from cx4_suite.sweep import local_executor
from cx4_suite.sweep import sweep

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import chapter_baseline  # pylint: disable=wrong-import-position

SWEEP_GRID = {'kp': [800, 1600, 3200, 6400], 'v_max': [0.07, 0.12]}  # 8 track runs
MEMORY_EPISODES = 20
SWEEP_REPEATS = 3
NO_ACTION = np.zeros(0)


def run_episode(env):
  """Runs one episode; returns its control steps."""
  return sum(1 for _ in episodes.steps(env)) - 1


def timed(function, repeats):
  """Returns the median wall time of `function()` over `repeats` calls, and its last result."""
  times, result = [], None
  for _ in range(repeats):
    start = time.perf_counter()
    result = function()
    times.append(time.perf_counter() - start)
  return statistics.median(times), result


def record_inputs(env):
  """Runs one episode; returns its start state and each control step's ctrl and eq_active.

  Replaying them steps exactly the episode's physics (contacts, weld and all)
  with no controller, task or dm_control bookkeeping.
  """
  env.reset()
  raw_model, raw_data = env.physics.model.ptr, env.physics.data.ptr
  state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
  start = np.empty(mujoco.mj_stateSize(raw_model, state_spec))
  mujoco.mj_getState(raw_model, raw_data, start, state_spec)
  inputs = []
  time_step = env.step(NO_ACTION)
  inputs.append((raw_data.ctrl.copy(), raw_data.eq_active.copy()))
  while not time_step.last():
    time_step = env.step(NO_ACTION)
    inputs.append((raw_data.ctrl.copy(), raw_data.eq_active.copy()))
  return start, inputs


def physics_only(raw_model, start, inputs, substeps):
  """Steps the recorded episode's physics alone."""
  data = mujoco.MjData(raw_model)
  mujoco.mj_setState(raw_model, data, start, mujoco.mjtState.mjSTATE_INTEGRATION)
  for ctrl, eq_active in inputs:
    data.ctrl[:] = ctrl
    data.eq_active[:] = eq_active
    mujoco.mj_step(raw_model, data, substeps)
  return data


def ik_profile(env):
  """Times every IK solve of one episode; returns (microseconds, iterations) arrays."""
  solver = env.task.solver
  original = solver.solve
  micros, iterations = [], []

  def timed_solve(*args, **kwargs):
    start = time.perf_counter()
    result = original(*args, **kwargs)
    micros.append((time.perf_counter() - start) * 1e6)
    iterations.append(result.iterations)
    return result

  solver.solve = timed_solve
  try:
    run_episode(env)
  finally:
    del solver.solve
  return np.array(micros), np.array(iterations)


def ik_bytes_per_call(env):
  """Returns the bytes allocated by one warm IK solve (tracemalloc's peak)."""
  solver = env.task.solver
  target = env.physics.end_effector_position()
  joints = env.physics.arm_joint_positions()
  solver.solve(joints, target, (0.0, 0.0, -1.0))
  tracemalloc.start()
  solver.solve(joints, target + [0.001, 0.0, 0.0], (0.0, 0.0, -1.0))
  peak = tracemalloc.get_traced_memory()[1]
  tracemalloc.stop()
  return peak


def warm_worker(delay):
  """Imports the package in a worker (done once per process) and returns its pid."""
  importlib.import_module('cx4_suite.sweep')
  time.sleep(delay)
  return os.getpid()


def sweep_time(workers):
  """Returns (seconds to start the pool and import cx4_suite in every worker,
  seconds of the 8-run sweep on that warm pool)."""
  start = time.perf_counter()
  with local_executor(workers) as pool:
    pids = set()
    while len(pids) < workers:  # a short sleep per task spreads them over the workers
      pids.update(pool.map(warm_worker, [0.05] * workers))
    warm = time.perf_counter()
    records = sweep('track', SWEEP_GRID, executor=pool)
    done = time.perf_counter()
  assert not any(record['error'] for record in records)
  return warm - start, done - warm


MEMORY_SCRIPT = """
import resource, numpy as np
from cx4_suite import episodes
from cx4_suite import suite
def rss_mb():
  return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
def episode():
  env = suite.load('cx4', 'pick_place')
  time_step = env.reset()
  while not time_step.last():
    time_step = env.step(np.zeros(0))
episode()
first = rss_mb()
for _ in range({episodes}):
  episode()
print(first, rss_mb())
"""


def memory():
  """Returns (peak RSS after one episode, after MEMORY_EPISODES more), in MB, of a fresh process."""
  output = subprocess.run([sys.executable, '-c', MEMORY_SCRIPT.format(episodes=MEMORY_EPISODES)],
                          check=True, capture_output=True, text=True).stdout
  first, last = map(float, output.split())
  return first, last


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=5)
  args = parser.parse_args()

  env = suite.load('cx4', 'pick_place')
  start, inputs = record_inputs(env)
  steps, substeps = len(inputs), 10
  physics_steps = steps * substeps
  replayed = physics_only(env.physics.model.ptr, start, inputs, substeps)
  replay_gap = np.linalg.norm(replayed.site_xpos[env.physics.object_site_id]
                              - env.physics.object_position())
  # Interleaved, so that a change in the machine's load falls on all three alike.
  times = {'physics': [], 'episode': [], 'chapter': []}
  chapter = None
  for repeat in range(args.repeats):
    times['physics'].append(
        timed(lambda: physics_only(env.physics.model.ptr, start, inputs, substeps), 1)[0])
    times['episode'].append(timed(lambda: run_episode(env), 1)[0])
    if repeat % 2 == 0:
      chapter_time, chapter = timed(chapter_baseline.run_episode, 1)
      times['chapter'].append(chapter_time)
  physics_s, episode_s, chapter_s = (statistics.median(times[k])
                                     for k in ('physics', 'episode', 'chapter'))
  metrics = env.task.episode_metrics(env.physics)
  micros, iterations = ik_profile(env)
  ik_bytes = ik_bytes_per_call(env)
  sweeps = {1: [], 2: []}
  for _ in range(SWEEP_REPEATS):
    for workers in (1, 2):
      sweeps[workers].append(sweep_time(workers))
  (start_1, sweep_1), (start_2, sweep_2) = (
      [statistics.median(column) for column in zip(*sweeps[workers])] for workers in (1, 2))
  rss_first, rss_last = memory()

  print(f'machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores,'
        f' Python {platform.python_version()}, MuJoCo {mujoco.__version__}')
  print(f'episode: {steps} control steps, {physics_steps} physics steps; ours success='
        f'{metrics["success"]} ({metrics["final_distance"]:.4f} m), chapter success='
        f'{chapter[2]} ({chapter[1]:.4f} m, {chapter[0]} control steps)')
  print(f'medians of {args.repeats} interleaved runs (chapter: {len(times["chapter"])})')
  print(f'  physics only          {physics_s * 1000:8.1f} ms   (the episode\'s own controls'
        f' replayed; its object ends {replay_gap * 1000:.3f} mm from the episode\'s)')
  print(f'  pick_place episode    {episode_s * 1000:8.1f} ms   {episode_s / physics_s:5.2f} x physics only')
  print(f'  chapter algorithm     {chapter_s * 1000:8.1f} ms   {chapter_s / episode_s:5.2f} x ours')
  print(f'IK: {len(micros)} solves, {micros.mean():.1f} us mean, {micros.max():.1f} us worst;'
        f' {iterations.mean():.2f} iterations mean, {iterations.max()} worst;'
        f' {micros.sum() / steps:.1f} us per control step; {ik_bytes} bytes allocated per solve')
  print(f'sweep of 8 track runs, median of {SWEEP_REPEATS}: 1 worker {sweep_1:.2f} s,'
        f' 2 workers {sweep_2:.2f} s, ratio {sweep_2 / sweep_1:.2f} (pools started and'
        f' cx4_suite imported first, in {start_1:.2f} s and {start_2:.2f} s)')
  print(f'memory: {rss_first:.0f} MB resident after one episode,'
        f' {rss_last:.0f} MB after {MEMORY_EPISODES} more')


if __name__ == '__main__':
  main()
