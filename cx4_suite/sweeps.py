"""Task parameter sweeps on local worker processes or a Dask cluster, streamed to JSON Lines.

    import cx4_suite
    records = cx4_suite.sweep('pick_place', {'v_max': [0.05, 0.1]}, episodes=3, out='runs.jsonl')

    from cx4_suite import sweeps
    for record in sweeps.stream('track', {'kp': [800]}, episodes=10**6, out='runs.jsonl'):
      ...

`sweep` (also `cx4_suite.sweep`) returns every run's record; `stream` yields
them as they finish, holding none of them, so a sweep of any number of runs
runs in flat memory (the command line streams).

A sweep runs every combination of the grid's values, each with every seed, one
environment per run, in the worker that runs it. The calling process appends
each finished run to `out` as one line (a `results.Writer`, which locks the
file for the whole sweep), so a killed sweep leaves only whole lines (at worst
a torn last line, which `resume=True` drops) and resuming runs exactly the
runs that are missing. At most `IN_FLIGHT` runs are handed to the executor at
a time.

A run is identified by its params, seed and policy as the records store them,
with every number compared as a float: 800 and 800.0 are one value, True and 1
are two. Grid values that have a `to_dict()` method (composers) are stored as
their dicts, and a composer is the same value as its dict, whether that dict
lists the arguments left at their defaults or not. A policy is stored by name
(`policy_name`), so resuming with another policy runs every run again for it.

Results do not depend on the executor or on the number of workers: a run's
record depends only on the task, its params and its seed (wall_time aside).
"""

import concurrent.futures
import contextlib
import ctypes
import dataclasses
import itertools
import json
import math
import multiprocessing
import os
import pickle
import signal
import sys
import threading
import time
import typing

from cx4_suite import composers
from cx4_suite import episodes
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import outputs
from cx4_suite import results
from cx4_suite import suite
from cx4_suite import validation

PR_SET_PDEATHSIG = 1  # Linux prctl option: the signal a process gets when its parent dies
PARENT_POLL_INTERVAL = 1.0  # s between a worker's checks that its parent is alive
ORPHAN_EXIT_STATUS = 1  # a worker's exit status when its parent has died
EXECUTOR_METHODS = ('submit', 'map')  # what a sweep uses of its executor
IN_FLIGHT = 256  # runs handed to the executor ahead of their results: memory stays flat
# A Dask task costs its client, scheduler and worker about 6 ms of CPU between them and a
# round trip on a 2-core machine, more when it is loaded (BENCHMARKS.md, Dask's overhead on
# 2 cores): runs go to a Dask executor several to a task.
DASK_RUNS_PER_TASK = 4  # runs a Dask task carries at most
DASK_TASK_SPLIT = 8  # a Dask task carries at most 1/DASK_TASK_SPLIT of the runs not yet sent


@dataclasses.dataclass(frozen=True)
class Run:
  """One run of a sweep: the grid's values for it, its seed and its policy's name."""
  params: dict
  seed: int
  policy: typing.Optional[str] = None

  @property
  def key(self):
    """The identity of the run in a results file."""
    return run_key(self.params, self.seed, self.policy)


def run_key(params, seed, policy=None):
  """Returns the hashable identity of a run, the same for its live params and its record.

  `policy` is the run's `policy_name` (a record's 'policy'; None for a scripted task).

  Raises:
    TypeError: for a value that a record cannot store (see `results.json_form`).
    ValueError, OverflowError: for a number that is not finite, or too large for a float.
  """
  return _value_key(params), _value_key(seed), policy


policy_name = episodes.policy_name  # what a record stores of a sweep's policy


def sweep(task_name, grid, episodes=1, seed=0, executor=None, out=None, resume=False,
          policy=None, progress=None):
  """Runs every combination of `grid` with every seed and returns the run records.

  Args:
    task_name: a task of the cx4 domain, or 'module:factory' (see `suite.register_task`);
      one registered in this process is registered in the workers too.
    grid: dict of task keyword argument name -> non-empty list of values; an empty
      dict sweeps the seeds with the task's defaults.
    episodes: seeds per combination, `seed .. seed + episodes - 1`.
    seed: the first seed.
    executor: a `concurrent.futures.Executor` (for a Dask cluster, a
      `distributed.Client`'s `get_executor()`, or `dask_executor`); None runs a
      local process pool with one worker per core.
    out: path of the JSON Lines results file, or None to keep results in memory.
    resume: True or False; with `out`, keep the runs already in the file and run
      only the others; without it an existing non-empty `out` is an error.
    policy: a picklable `policy(time_step) -> action` for agent tasks, or 'expert'
      for each run's packaged expert.
    progress: optional factory `progress(total=n)` of an object with `update(n)`
      and `close()` (for example `tqdm.tqdm`), told of each run that finishes.

  Returns:
    One record per run in grid order, seeds innermost: dicts with 'task',
    'params', 'seed', 'policy' (its `policy_name`), 'metrics', 'episode_return'
    (the sum of its rewards), 'wall_time' and 'error' (None or the reason the
    episode failed), those already in `out` included (the runs of this policy
    only: a record without 'policy' is of None, a scripted task's).

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: for a bad task,
      grid, value, episodes, seed, resume, policy, executor or progress, or an
      `out` that the output-file policy refuses (`outputs`: not a regular file, in
      a missing or read-only folder) or that is in use by another sweep or holds
      anything but runs of this task, before any run starts.
    errors.SweepInterruptedError: if a worker died; the finished runs are in `out`.
    errors.ResultsFileError: if a record could not be saved (a full disk); the
      runs saved before it are kept.
  """
  by_key = {_record_key(record): record for record in stream(
      task_name, grid, episodes, seed, executor, out, resume, policy, progress)}
  name = policy_name(policy)
  return [by_key[run_key(params, run_seed, name)]
          for params, run_seed in _combinations(grid, evaluation.seeds(seed, episodes))]


def stream(task_name, grid, episodes=1, seed=0, executor=None, out=None, resume=False,
           policy=None, progress=None):
  """Runs the sweep `sweep` runs, yielding each run's record as soon as it is known: those
  already in `out` first (with `resume`), then each run as it finishes.

  Arguments are as for `sweep`, and checked when `stream` is called; the grid's
  values are tried, and `out` opened and locked, at the first record asked for. No
  record is kept: memory stays flat however many runs the grid and `episodes`
  make. Close the generator (or use it up) to release `out` and the executor.

  Raises:
    As `sweep`, while iterating.
  """
  _check_arguments(executor, policy, progress, out)
  resume = validation.boolean('resume', resume)
  seeds = evaluation.seeds(seed, episodes)
  if out is not None:
    outputs.check(out, 'out', append=True)
  elif resume:
    raise errors.InvalidParameterError('resume=True needs an out file, got out=None',
                                       parameter='resume', value=resume)
  return _stream(suite.portable_task(task_name), grid, seeds, executor, out, resume, policy,
                 progress)


def _stream(task, grid, seeds, executor, out, resume, policy, progress):
  """The generator of `stream`, of the task `task` (a name or a `suite.Registration`)."""
  task_name = suite.registered_name(task)
  with _results_file(out, task_name, resume) as (existing, write), \
      _executor_or_local(executor) as pool:
    if isinstance(pool, concurrent.futures.ProcessPoolExecutor):
      _check_picklable(policy)
      _check_sendable(task)
    _check_runs(task, grid, seeds, policy, pool)
    belongs = _member_test(grid, seeds, policy_name(policy))
    done = set()
    for record in existing:
      key = _record_key(record)
      if key not in done and belongs(key):
        done.add(key)
        yield record
    missing = (run for run in _runs(grid, seeds, policy) if run.key not in done)
    total = len(seeds) * math.prod(len(values) for values in grid.values()) - len(done)
    for record in _run_all(pool, task, missing, total, policy, progress):
      write(record)
      yield record


def plan(task_name, grid, episodes=1, seed=0, policy=None, executor=None):
  """Returns the sweep's runs after checking the grid, seeds and policy.

  Every value is tried by loading and resetting the task with that value alone,
  the other kwargs at their defaults, so the task's own error reports it. A
  value refused alone is tried with the grid's combinations of the other keys'
  values, and accepted if one of them loads (a time_limit too short for the
  default speed may suit a faster v_max of the grid); a combination that the
  task rejects is recorded as its run's error. With an `executor` the tries run
  on it, in parallel: each costs an environment build, and serially they would
  hold back every worker.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: as in `sweep`.
  """
  seeds = evaluation.seeds(seed, episodes)
  _check_runs(suite.portable_task(task_name), grid, seeds, policy, executor)
  return list(_runs(grid, seeds, policy))


def _check_runs(task, grid, seeds, policy, executor):
  """Checks the grid's shape, then each of its values as `plan` says, on `executor`."""
  _check_grid_shape(suite.registered_name(task), grid)
  settings = [(key, value) for key, values in grid.items() for value in values] or [(None, None)]
  count = len(settings)
  apply = executor.map if executor is not None else map
  for _ in apply(_check_setting, [task] * count, settings, [grid] * count, [seeds[0]] * count,
                 [policy] * count):
    pass


def _combinations(grid, seeds):
  """Yields (params, seed) of every run of the grid, in grid order, seeds innermost."""
  for values in itertools.product(*grid.values()):
    for run_seed in seeds:
      yield dict(zip(grid, values)), run_seed


def _runs(grid, seeds, policy):
  """Yields the `Run`s of the grid, in grid order, one at a time."""
  name = policy_name(policy)
  for params, run_seed in _combinations(grid, seeds):
    yield Run(params=params, seed=run_seed, policy=name)


def _member_test(grid, seeds, policy):
  """Returns whether a run key (`run_key`) is one of the grid's runs, without listing them."""
  combinations = {_value_key(dict(zip(grid, values))) for values in itertools.product(
      *grid.values())}
  first, last = float(seeds[0]), float(seeds[-1])

  def belongs(key):
    params, seed_text, run_policy = key
    seed_value = json.loads(seed_text)
    return (params in combinations and run_policy == policy
            and isinstance(seed_value, float) and seed_value.is_integer()
            and first <= seed_value <= last)

  return belongs


def run_one(task, params, seed, policy=None):
  """Loads the task with `params` and `seed`, runs one episode and returns its record.

  `task` is a task's name, or the `suite.Registration` of one registered in the
  process that sent it, which is registered here first. A task error at load (a
  combination of values the task rejects) is recorded as the run's error like a
  failed episode.
  """
  task_name = suite.registered_name(task)
  try:
    env = evaluation.load(task_name, params, seed)
  except errors.Cx4Error as failure:
    return _record(task_name, params, seed, policy, {'success': False}, 0.0,
                   f'{type(failure).__name__}: {failure}')
  result = evaluation.run_episode(env, policy)
  return _record(task_name, params, seed, policy, evaluation.json_ready(result.metrics),
                 result.wall_time, result.error, result.episode_return)


def run_runs(task, runs, policy=None):
  """Runs `runs`, (params, seed) pairs of `task`, one after another, and returns their
  records: all of them, or those of the runs before the first that raised.

  The first run's exception propagates, as from `run_one`; a later run's stops the task,
  and the sweep sends that run and those after it out again, so it is raised from a task
  of its own runs, where the first.
  """
  records = []
  for params, seed in runs:
    try:
      records.append(run_one(task, params, seed, policy))
    except Exception:  # pylint: disable=broad-except
      if not records:
        raise
      break
  return records


def local_executor(workers=None):
  """Returns a process pool of `workers` processes (default: one per core).

  Workers are started with 'spawn', so no state of the calling process (threads,
  locks, a loaded simulation) is shared with them. A worker exits when the
  process that made the pool dies, even by SIGKILL (within about a second; at
  once on Linux, where it also exits when the thread that started it ends:
  submit from a thread that outlives the pool).
  """
  if workers is not None:
    validation.integer('workers', workers, 1)
  return concurrent.futures.ProcessPoolExecutor(
      max_workers=int(workers or os.cpu_count()),
      mp_context=multiprocessing.get_context('spawn'),
      initializer=_exit_with_parent, initargs=(os.getpid(),))


@contextlib.contextmanager
def dask_executor(address):
  """Yields an Executor that runs on the Dask scheduler at `address`, closing the client after.

  Raises:
    InvalidParameterError: for an address that is not a str ('tcp://host:8786'), or
      where no scheduler can be reached.
    MissingExtraError: without Dask's distributed package (the `cx4_suite[dask]` extra).
  """
  if not isinstance(address, str):
    raise validation.invalid('address', "must be a Dask scheduler's address (a str such as"
                                        " 'tcp://127.0.0.1:8786')", address)
  try:
    import distributed  # pylint: disable=import-outside-toplevel
  except ImportError as missing:
    raise errors.MissingExtraError(
        "a Dask scheduler needs dask's distributed: pip install 'cx4_suite[dask]'") from missing
  try:
    client = distributed.Client(address)
  except (OSError, ValueError, TypeError) as failure:  # unreachable, or no scheduler address
    raise errors.InvalidParameterError(
        f'address {address!r}: no Dask scheduler can be reached there'
        f' ({type(failure).__name__}: {failure})', parameter='address', value=address) from failure
  with client:
    yield client.get_executor()


def _check_arguments(executor, policy, progress, out):
  """Checks the arguments of `sweep` that no task needs to check, naming the one that is bad.

  A policy given as a string is left to `episodes.check_policy`.
  """
  if executor is not None and not all(callable(getattr(executor, name, None))
                                      for name in EXECUTOR_METHODS):
    raise errors.InvalidParameterError(
        'executor must be a concurrent.futures.Executor (local_executor(), a Dask'
        " client's get_executor()) or None for a local process pool, got"
        f' {validation.shown(executor)}')
  if policy is not None and not isinstance(policy, str) and not callable(policy):
    raise errors.InvalidParameterError(
        f"policy must be a callable policy(time_step) -> action, {episodes.EXPERT!r} or None,"
        f' got {validation.shown(policy)}')
  if progress is not None and not callable(progress):
    raise errors.InvalidParameterError(
        f'progress must be a callable progress(total=n), such as tqdm.tqdm, or None, got'
        f' {validation.shown(progress)}')
  if out is not None and not isinstance(out, (str, bytes, os.PathLike)):
    raise errors.InvalidParameterError(
        f'out must be the path of a results file or None, got {validation.shown(out)}')


def _check_grid_shape(task_name, grid):
  """Checks that the grid maps tunable kwarg names to non-empty lists of distinct values."""
  if not isinstance(grid, dict):
    raise errors.InvalidParameterError(
        f'grid must be a dict of parameter name -> list of values, got {grid!r}')
  tunable = suite.tunable_parameters(task_name)
  for key, values in grid.items():
    if key in suite.NOT_TUNABLE:
      raise errors.InvalidParameterError(
          f'{key!r} cannot be a grid key: seeds come from seed and episodes;'
          f' tunable parameters of {task_name!r}: {", ".join(tunable)}')
    if key not in tunable:
      raise errors.UnknownParameterError(
          f'task {task_name!r} has no parameter {key!r};'
          f' tunable parameters: {", ".join(tunable)}')
    if not isinstance(values, list) or not values:
      raise errors.InvalidParameterError(
          f'grid[{key!r}] must be a non-empty list of values, got {values!r}')
    _check_distinct(key, values)


def _check_setting(task, setting, grid, seed, policy):
  """Checks that the grid value `setting` (key, value) loads alone or in one of the grid's
  combinations, and the policy against it; raises the error of the value alone if none does."""
  task_name = suite.registered_name(task)
  key, value = setting
  if key is None:
    return _try(task_name, {}, seed, policy)
  try:
    _try(task_name, {key: value}, seed, policy)
  except errors.Cx4Error:
    others = {name: values for name, values in grid.items() if name != key}
    for values in itertools.product(*others.values()):
      try:
        return _try(task_name, {key: value, **dict(zip(others, values))}, seed, policy)
      except errors.Cx4Error:
        continue
    raise
  return None


def _check_picklable(policy):
  """Raises `InvalidParameterError` unless `policy` can travel to a worker process."""
  try:
    pickle.dumps(policy)
  except (pickle.PicklingError, TypeError, AttributeError) as failure:
    raise errors.InvalidParameterError(
        f'policy {policy!r} cannot be sent to the sweep\'s worker processes ({failure}): pass'
        " a function defined at a module's top level, or 'expert'") from None


def _check_sendable(task):
  """Raises `InvalidParameterError` unless a task registered here can travel to a worker
  process (`suite.portable_task`), its factory pickled by reference."""
  try:
    pickle.dumps(task)
  except (pickle.PicklingError, TypeError, AttributeError) as failure:
    raise errors.InvalidParameterError(
        f'task {suite.registered_name(task)!r} cannot be sent to the sweep\'s worker processes ({failure}):'
        " register a factory defined at a module's top level, or name the task"
        " 'module:factory'") from None


def _try(task_name, params, seed, policy):
  """Loads and resets the task with `params` and checks the policy against it.

  A divergence is left to the run to record.
  """
  env = evaluation.load(task_name, params, seed)
  episodes.check_policy(env, policy, task_name)
  try:
    env.reset()
  except evaluation.DIVERGENCE:
    pass


def _check_distinct(key, values):
  seen = set()
  for value in values:
    try:
      text = _value_key(value)
    except (TypeError, ValueError, OverflowError):
      raise errors.InvalidParameterError(
          f'grid[{key!r}] value {validation.shown(value)} must be a finite number, string,'
          ' bool, None, composer (an object with to_dict()), or a list, tuple or dict of'
          ' them') from None
    if text in seen:
      raise errors.InvalidParameterError(
          f'grid[{key!r}] lists {validation.shown(value)} more than once')
    seen.add(text)


def _value_key(value):
  """Returns the canonical JSON text of a value: numbers as floats, bools kept, keys sorted.

  Raises:
    TypeError, ValueError, OverflowError: as `run_key`.
  """
  return json.dumps(_canonical(results.json_form(value)), sort_keys=True, allow_nan=False)


def _canonical(value):
  """Returns a JSON form with every number a float, so that 800 and 800.0 compare equal,
  and every composer dict with all its arguments."""
  if isinstance(value, (int, float)) and not isinstance(value, bool):
    return float(value)
  if isinstance(value, list):
    return [_canonical(item) for item in value]
  if isinstance(value, dict):
    return {key: _canonical(item) for key, item in _full_composer_dict(value).items()}
  return value


def _full_composer_dict(value):
  """Returns the JSON form of the composer that a dict describes, its defaults and checked
  values filled in ({'composer': 'set_joint_damping', 'damping': 2} as
  `set_joint_damping(2.0)`'s); any other dict, or one describing no valid composer, as it is."""
  if not isinstance(value.get('composer'), str):
    return value
  try:
    return results.json_form(composers.from_dict(value))
  except errors.Cx4Error:
    return value


@contextlib.contextmanager
def _results_file(out, task_name, resume):
  """Yields (the records already in `out`, `write(record)`), both empty without `out`."""
  if out is None:
    yield [], lambda record: None
    return
  with results.Writer(out, task_name, resume) as writer:
    yield writer.records, writer.write


@contextlib.contextmanager
def _executor_or_local(executor):
  if executor is not None:
    yield executor
    return
  with local_executor() as pool:
    yield pool


def _run_all(pool, task, runs, total, policy, progress):
  """Yields the record of each of the `total` runs of the iterator `runs` as it finishes,
  handing at most `IN_FLIGHT` of them to `pool` at a time, in tasks of `_task_size` runs.

  A run whose worker died is skipped, and once every other run has finished,
  errors.SweepInterruptedError reports it, with the runs that a pool broken by
  the death could not take. Any other exception from a run propagates, and the
  runs not started are cancelled: at once from a task of one run; a task of
  several yields the records of the runs before the one that raised, and its
  other runs go out again, the one that raised first (`run_runs`).
  """
  bar = progress(total=total) if progress is not None else None
  runs, pending, lost, finished = iter(runs), {}, [], 0  # pending: future -> its runs, submit order
  try:
    while True:
      runs = _hand_out(pool, task, runs, total - finished, pending, policy, lost)
      if not pending:
        break
      done, _ = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
      for future in [future for future in pending if future in done]:
        task_runs = pending.pop(future)
        try:
          records = _records(future, task_runs)
        except _worker_lost_errors() as error:
          lost.append(error)
          continue
        if len(records) < len(task_runs):  # a run raised: it and those after it go out again
          runs = itertools.chain(task_runs[len(records):], runs)
        for record in records:
          finished += 1
          yield record
          if bar is not None:
            bar.update(1)
  finally:
    for future in pending:
      future.cancel()
    if bar is not None:
      bar.close()
  if lost:
    raise errors.SweepInterruptedError(
        f'{total - finished} of {total} runs lost their worker'
        f' ({type(lost[0]).__name__}: {str(lost[0]) or "no reason given"});'
        ' the finished runs are saved: resume the sweep to run the others')


def _hand_out(pool, task, runs, unfinished, pending, policy, lost):
  """Submits runs of the iterator `runs` to `pool`, in tasks of `_task_size` runs, until
  `IN_FLIGHT` runs are pending (`pending`: future -> its runs) or none is left, and returns
  the iterator of the runs not handed out (empty once `pool` broke, the error in `lost`).

  `unfinished` is the number of runs not finished, pending ones included.
  """
  in_flight = sum(len(task_runs) for task_runs in pending.values())
  while in_flight < IN_FLIGHT:
    size = min(_task_size(pool, unfinished - in_flight), IN_FLIGHT - in_flight)
    task_runs = list(itertools.islice(runs, size))
    if not task_runs:
      break
    try:
      pending[_submit(pool, task, task_runs, policy)] = task_runs
    except _worker_lost_errors() as error:  # a pool that a dead worker broke
      lost.append(error)
      return iter(())
    in_flight += len(task_runs)
  return runs


def _task_size(pool, unsent):
  """Returns how many runs the next task handed to `pool` carries, of the `unsent` runs not
  handed out yet: one for any executor but Dask's; on Dask's, up to DASK_RUNS_PER_TASK, and
  no more than 1/DASK_TASK_SPLIT of the runs not handed out, so that the last tasks are of
  one run each and no worker waits long at the end for another's task."""
  if not _is_dask(pool):
    return 1
  return max(1, min(DASK_RUNS_PER_TASK, unsent // DASK_TASK_SPLIT))


def _is_dask(pool):
  """Returns whether `pool` is a Dask client's executor (`distributed.Client.get_executor`)."""
  return ('distributed' in sys.modules
          and isinstance(pool, sys.modules['distributed'].cfexecutor.ClientExecutor))


def _submit(pool, task, task_runs, policy):
  """Hands the `Run`s `task_runs` to `pool` as one task and returns its future: one run as
  `run_one`, several as `run_runs`."""
  if len(task_runs) == 1:
    return pool.submit(run_one, task, task_runs[0].params, task_runs[0].seed, policy)
  return pool.submit(run_runs, task, [(run.params, run.seed) for run in task_runs], policy)


def _records(future, task_runs):
  """Returns the records of the done `future` of the runs `task_runs` (see `_submit`)."""
  result = future.result()
  return [result] if len(task_runs) == 1 else result


def _worker_lost_errors():
  """Returns the exception types of a future whose worker died (not a bug of its run)."""
  lost = (concurrent.futures.BrokenExecutor, concurrent.futures.CancelledError)
  if 'distributed' in sys.modules:
    lost += (sys.modules['distributed'].KilledWorker,)
  return lost


def _record(task_name, params, seed, policy, metrics, wall_time, error, episode_return=0.0):
  """Returns a run's record, its params and seed in their JSON form, as stored."""
  return {'task': task_name, 'params': results.json_form(params), 'seed': results.json_form(seed),
          'policy': policy_name(policy), 'metrics': metrics, 'episode_return': episode_return,
          'wall_time': wall_time, 'error': error}


def _record_key(record):
  """Returns `run_key` of a stored record; one written before records kept their policy
  is of None."""
  return run_key(record['params'], record['seed'], record.get('policy'))


def _exit_with_parent(parent_pid):
  """Makes this worker process exit when its parent, `parent_pid`, dies.

  On Linux the kernel kills it at once (PDEATHSIG); the poll serves the other
  platforms, and a parent that died before the `prctl` call, which PDEATHSIG misses.
  """
  if sys.platform.startswith('linux'):
    ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, ctypes.c_ulong(signal.SIGKILL))
  threading.Thread(target=_watch_parent, args=(parent_pid,), name='parent-watch',
                   daemon=True).start()


def _watch_parent(parent_pid):
  """Exits this process once its parent is no longer `parent_pid`: the parent has died."""
  while os.getppid() == parent_pid:
    time.sleep(PARENT_POLL_INTERVAL)
  os._exit(ORPHAN_EXIT_STATUS)  # pylint: disable=protected-access
