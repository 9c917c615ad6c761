"""What a task costs to load against its episode, and how a sweep's throughput grows with workers.

    .venv/bin/python benchmarks/scaling.py [--repeats 3]    (also part of make benchmark)

Load: `suite.load` of every built-in task, with its defaults and, where it takes
`randomize`, randomised (seeds 0, 1, ...: each a scene of its own), and `sort` of three
objects randomised (MORE_VARIANTS), each timed
against one episode of the environment it made (scripted tasks alone, agent tasks
under their packaged expert, or zero actions without one). Medians of `repeats`
loads, after one load that pays the process's first imports: a first load, which composes
and compiles the scene (`physics.forget_compiled_scenes` before it), and a load again of
the same scene, which copies the model compiled before. CPU time.

Sweep: SWEEP_RUNS scripted episodes (randomised pick_place, seeds 0 ..), each loaded
and run by `cx4_suite.sweeps.sweep`, on a warm pool of 1 and of 2 worker processes and on a
Dask LocalCluster of 2 worker processes (one thread each), with Dask's default worker
settings and with LEAN_WORKERS (its stack-sampling profiler off, no MALLOC_TRIM_THRESHOLD_
for the nanny to give each worker, and its servers' periodic checks made rarer). Wall time:
the workers run in parallel, which CPU time of this process cannot see; on a shared machine
another process's load falls on it, so the speed-up is the one measured then.
"""

import argparse
import logging
import os
import statistics
import time

from cx4_suite import episodes
from cx4_suite import errors
from cx4_suite import physics as physics_lib
from cx4_suite import suite
from cx4_suite.sweeps import local_executor
from cx4_suite.sweeps import sweep

from timing import machine  # pylint: disable=wrong-import-order

# Variants loaded besides each task's defaults and its randomised form.
MORE_VARIANTS = {'sort': (('3, randomised', {'objects': 3, 'randomize': True}),)}
SWEEP_TASK = 'pick_place'
SWEEP_GRID = {'randomize': [True]}
SWEEP_RUNS = 64  # episodes, one a seed
SPEEDUP_GOAL = 1.8  # on 2 workers against 1
LOAD_REPEATS = 3  # loads of each task and variant
WORKER_LOGGING = 'DASK_LOGGING__DISTRIBUTED'  # the level of a Dask worker's own log
# Dask settings a cluster can be started with (README, Sweeps): the profiler samples every
# worker thread's stack each 10 ms, and the nanny's MALLOC_TRIM_THRESHOLD_ of 64 KiB has glibc
# hand freed memory back to the system, and fault it in again, at every step; every server's
# event loop wakes each 20 ms to check its own health (tick), each 500 ms to read the system's
# counters (system monitor), and a worker's and nanny's each 100 ms to read its memory. Idle,
# a LocalCluster of 2 took 12% and 16% of a core with Dask's defaults, 1.9% and 2.0% with these.
LEAN_WORKERS = {'distributed.worker.profile.enabled': False,
                'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None,
                'distributed.admin.tick.interval': '1s',
                'distributed.admin.system-monitor.interval': '5s',
                'distributed.worker.memory.monitor-interval': '1s'}


def _episode_policy(env):
  """Returns the policy an episode of `env` is timed with: None for a scripted task, the
  packaged expert where there is one, else zeros within the action spec."""
  if not episodes.needs_policy(env):
    return None
  try:
    return episodes.expert_policy(env)
  except errors.UnknownNameError:
    return episodes.zeros_policy(env.action_spec())


def load_times(repeats):
  """Returns rows (task, variant, first load s, load again s, episode s, steps) of every
  built-in task."""
  suite.load('cx4', 'pick_place')  # the process's first imports and parses
  rows = []
  for _, name in suite.ALL_TASKS:
    variants = [('fixed', {})]
    if 'randomize' in suite.tunable_parameters(name):
      variants.append(('randomised', {'randomize': True}))
    variants += MORE_VARIANTS.get(name, ())
    for variant, kwargs in variants:
      firsts, agains, runs, steps = [], [], [], 0
      for seed in range(repeats):
        task_kwargs = {**kwargs, 'random': seed}
        physics_lib.forget_compiled_scenes()
        firsts.append(_timed_load(name, task_kwargs)[1])
        env, seconds = _timed_load(name, task_kwargs)
        agains.append(seconds)
        policy = _episode_policy(env)
        start = time.process_time()
        steps = sum(1 for _ in episodes.steps(env, policy)) - 1
        runs.append(time.process_time() - start)
      rows.append((name, variant, statistics.median(firsts), statistics.median(agains),
                   statistics.median(runs), steps))
  return rows


def _timed_load(name, task_kwargs):
  """Returns (the environment `suite.load` of task `name` makes, the CPU time it took, s)."""
  start = time.process_time()
  env = suite.load('cx4', name, task_kwargs=task_kwargs)
  return env, time.process_time() - start


def _warm(delay):
  """Imports the package in a worker (once a process) and returns its pid."""
  import cx4_suite.sweeps  # pylint: disable=import-outside-toplevel,unused-import
  time.sleep(delay)
  return os.getpid()


def _timed_sweep(executor):
  """Returns the episodes per second of the sweep on `executor`."""
  start = time.perf_counter()
  records = sweep(SWEEP_TASK, SWEEP_GRID, episodes=SWEEP_RUNS, executor=executor)
  elapsed = time.perf_counter() - start
  failed = [record['error'] for record in records if record['error']]
  if failed:
    raise RuntimeError(f'{len(failed)} sweep runs failed, the first: {failed[0]}')
  return len(records) / elapsed


def local_rate(workers):
  """Returns the sweep's episodes per second on a warm pool of `workers` processes."""
  with local_executor(workers) as pool:
    pids = set()
    while len(pids) < workers:
      pids.update(pool.map(_warm, [0.05] * workers))
    return _timed_sweep(pool)


def dask_rate(workers, settings=None):
  """Returns the sweep's episodes per second on a warm Dask LocalCluster of `workers`
  processes of one thread each, started under the Dask config `settings` (None: Dask's)."""
  import dask  # pylint: disable=import-outside-toplevel
  import distributed  # pylint: disable=import-outside-toplevel
  logger = logging.getLogger('distributed')  # the scheduler's, in this process
  level, environment = logger.level, os.environ.get(WORKER_LOGGING)
  logger.setLevel(logging.ERROR)
  os.environ[WORKER_LOGGING] = 'error'  # the workers', which they read as they start
  try:
    with dask.config.set(settings or {}), \
        distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                 dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
        distributed.Client(cluster) as client:
      client.run(_warm, 0.0)
      return _timed_sweep(client.get_executor())
  finally:
    logger.setLevel(level)
    if environment is None:
      del os.environ[WORKER_LOGGING]
    else:
      os.environ[WORKER_LOGGING] = environment


def sweep_rates():
  """Returns {setting: episodes per second} of the sweep on 1 and 2 local workers and on a
  Dask LocalCluster of 2, with Dask's worker settings and with LEAN_WORKERS."""
  return {'1 worker': local_rate(1), '2 workers': local_rate(2),
          'Dask LocalCluster of 2': dask_rate(2),
          'Dask, lean workers': dask_rate(2, LEAN_WORKERS)}


def report(repeats):
  """Prints the load times and the sweep's scaling, each goal beside its figure."""
  print(f'load against episode: suite.load of every built-in task, median of {repeats} loads'
        ' (randomised: seeds 0 ..): the first (composing and compiling the scene) and again'
        ' (the compiled scene copied), against one episode of what it loaded; CPU time')
  print(f'  {"task":<22} {"variant":<13} {"first":>9} {"again":>9} {"episode":>9} {"steps":>6}'
        f' {"first/episode":>14}')
  for name, variant, first, again, run, steps in load_times(repeats):
    print(f'  {name:<22} {variant:<13} {first * 1000:7.0f}ms {again * 1000:7.0f}ms'
          f' {run * 1000:7.0f}ms {steps:>6} {first / run:13.2f}x')
  rates = sweep_rates()
  one = rates['1 worker']
  print(f'sweep of {SWEEP_RUNS} scripted episodes ({SWEEP_TASK} {SWEEP_GRID}, one load and'
        ' episode a seed), warm workers, wall time:')
  for setting, rate in rates.items():
    goal = f'   goal >= {SPEEDUP_GOAL:g}x on 2: {"met" if rate / one >= SPEEDUP_GOAL else "NOT met"}'
    print(f'  {setting:<24} {rate:6.2f} episodes/s {rate / one:6.3f}x'
          + (goal if setting != '1 worker' else ''))
  return rates


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=LOAD_REPEATS)
  print(machine())
  report(parser.parse_args().repeats)


if __name__ == '__main__':
  main()
