"""Task parameter sweeps on local worker processes or a Dask cluster, streamed to JSON Lines.

    from cx4_suite.sweep import sweep
    records = sweep('pick_place', {'v_max': [0.05, 0.1]}, episodes=3, out='runs.jsonl')

A sweep runs every combination of the grid's values, each with every seed, one
environment per run, in the worker that runs it. Each finished run is appended
to `out` as one JSON object on its own line, written by the calling process
with a single `os.write` to a file opened with O_APPEND, then fsynced, so
a killed sweep leaves only whole lines (at worst a torn last line, which
`resume=True` drops) and resuming runs exactly the runs that are missing.

Results do not depend on the executor or on the number of workers: a run's
record depends only on the task, its params and its seed (wall_time aside).
"""

import concurrent.futures
import contextlib
import dataclasses
import itertools
import json
import multiprocessing
import os
import sys

from cx4_suite import errors
from cx4_suite import evaluation

NEWLINE = b'\n'
RECORD_KEYS = {'task', 'params', 'seed', 'metrics'}  # every run record has these
FILE_MODE = 0o644  # permissions of a new results file



@dataclasses.dataclass(frozen=True)
class Run:
  """One run of a sweep: the grid's values for it and its seed."""
  params: dict
  seed: int

  @property
  def key(self):
    """The identity of the run in a results file."""
    return run_key(self.params, self.seed)


def run_key(params, seed):
  """Returns the hashable identity of a run; JSON makes tuples and lists the same."""
  return json.dumps(params, sort_keys=True), seed


def sweep(task_name, grid, episodes=1, seed=0, executor=None, out=None, resume=False,
          policy=None, progress=None):
  """Runs every combination of `grid` with every seed and returns the run records.

  Args:
    task_name: a task of the cx4 domain.
    grid: dict of task keyword argument name -> non-empty list of values; an empty
      dict sweeps the seeds with the task's defaults.
    episodes: seeds per combination, `seed .. seed + episodes - 1`.
    seed: the first seed.
    executor: a `concurrent.futures.Executor` (for a Dask cluster, a
      `distributed.Client`'s `get_executor()`, or `dask_executor`); None runs a
      local process pool with one worker per core.
    out: path of the JSON Lines results file, or None to keep results in memory.
    resume: with `out`, keep the runs already in the file and run only the others;
      without it an existing non-empty `out` is an error.
    policy: a picklable `policy(time_step) -> action` for agent tasks.
    progress: optional factory `progress(total=n)` of an object with `update(n)`
      and `close()` (for example `tqdm.tqdm`), told of each run that finishes.

  Returns:
    One record per run in grid order, seeds innermost: dicts with 'task',
    'params', 'seed', 'metrics', 'wall_time' and 'error' (None or the reason the
    episode failed), those already in `out` included.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: for a bad task,
      grid, value, episodes, seed or policy, or an `out` that cannot be used,
      before any run starts.
    errors.SweepInterruptedError: if a worker died; the finished runs are in `out`.
  """
  with _executor_or_local(executor) as pool:
    runs = plan(task_name, grid, episodes, seed, policy, executor=pool)
    finished = _existing_records(out, task_name, resume)
    missing = [run for run in runs if run.key not in finished]
    if missing:
      with _writer(out) as write:
        for record in _run_all(pool, task_name, missing, policy, progress):
          write(record)
          finished[run_key(record['params'], record['seed'])] = record
  return [finished[run.key] for run in runs]


def plan(task_name, grid, episodes=1, seed=0, policy=None, executor=None):
  """Returns the sweep's runs after checking the grid, seeds and policy.

  Every value is tried by loading and resetting the task with that value alone,
  the other kwargs at their defaults, so the task's own error reports it; a
  combination of accepted values that the task rejects is recorded as its
  run's error. With an `executor` the tries run on it, in parallel: each costs
  an environment build, and serially they would hold back every worker.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: as in `sweep`.
  """
  seed_list = evaluation.seeds(seed, episodes)
  _check_grid_shape(task_name, grid)
  settings = [{key: value} for key, values in grid.items() for value in values] or [{}]
  count = len(settings)
  apply = executor.map if executor is not None else map
  for _ in apply(_check_setting, [task_name] * count, settings, [seed_list[0]] * count,
                 [policy] * count):
    pass
  combinations = itertools.product(*grid.values())
  return [Run(params=dict(zip(grid, values)), seed=s)
          for values in combinations for s in seed_list]


def run_one(task_name, params, seed, policy=None):
  """Loads the task with `params` and `seed`, runs one episode and returns its record.

  A task error at load (a combination of values the task rejects) is recorded
  as the run's error like a failed episode.
  """
  try:
    env = evaluation.load(task_name, params, seed)
  except errors.Cx4Error as failure:
    return _record(task_name, params, seed, {'success': False}, 0.0,
                   f'{type(failure).__name__}: {failure}')
  result = evaluation.run_episode(env, policy)
  return _record(task_name, params, seed, evaluation.json_ready(result.metrics),
                 result.wall_time, result.error)


def read_records(path):
  """Returns the records of a JSON Lines results file, ignoring a torn last line.

  Raises:
    InvalidParameterError: for a complete line that is not a run record.
  """
  with open(path, 'rb') as results:
    content = results.read()
  return [_parse_line(path, number, line)
          for number, line in enumerate(_whole_lines(content), start=1)]


def local_executor(workers=None):
  """Returns a process pool of `workers` processes (default: one per core).

  Workers are started with 'spawn', so no state of the calling process (threads,
  locks, a loaded simulation) is shared with them.
  """
  if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                              or workers < 1):
    raise errors.InvalidParameterError(f'workers must be an integer >= 1, got {workers!r}')
  return concurrent.futures.ProcessPoolExecutor(
      max_workers=workers or os.cpu_count(),
      mp_context=multiprocessing.get_context('spawn'))


@contextlib.contextmanager
def dask_executor(address):
  """Yields an Executor that runs on the Dask scheduler at `address`, closing the client after.

  Raises:
    ImportError: without Dask's distributed package (the `cx4_suite[dask]` extra).
    OSError: if the scheduler cannot be reached.
  """
  try:
    import distributed  # pylint: disable=import-outside-toplevel
  except ImportError as missing:
    raise ImportError(
        "a Dask scheduler needs dask's distributed: pip install 'cx4_suite[dask]'") from missing
  with distributed.Client(address) as client:
    yield client.get_executor()


def _check_grid_shape(task_name, grid):
  """Checks that the grid maps tunable kwarg names to non-empty lists of distinct values."""
  if not isinstance(grid, dict):
    raise errors.InvalidParameterError(
        f'grid must be a dict of parameter name -> list of values, got {grid!r}')
  tunable = evaluation.tunable_parameters(task_name)
  for key, values in grid.items():
    if key in evaluation.NOT_TUNABLE:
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


def _check_setting(task_name, setting, seed, policy):
  """Loads and resets the task with `setting` and checks the policy against it.

  A divergence is left to the run to record.
  """
  env = evaluation.load(task_name, setting, seed)
  evaluation.check_policy(env, policy, task_name)
  try:
    env.reset()
  except evaluation.DIVERGENCE:
    pass


def _check_distinct(key, values):
  seen = set()
  for value in values:
    try:
      text = json.dumps(value, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError):
      raise errors.InvalidParameterError(
          f'grid[{key!r}] value {value!r} must be a finite number, string, bool,'
          ' None, or a list or tuple of them') from None
    if text in seen:
      raise errors.InvalidParameterError(f'grid[{key!r}] lists {value!r} more than once')
    seen.add(text)


def _existing_records(out, task_name, resume):
  """Returns {run key: record} of the runs already in `out` (empty for a new sweep)."""
  if out is None:
    if resume:
      raise errors.InvalidParameterError('resume=True needs an out file, got out=None')
    return {}
  if not os.path.exists(out) or os.path.getsize(out) == 0:
    return {}
  if not resume:
    raise errors.InvalidParameterError(
        f'{out} already holds results: resume that sweep (resume=True, --resume)'
        ' or choose a new file')
  _drop_torn_tail(out)
  finished = {}
  for record in read_records(out):
    if record['task'] != task_name:
      raise errors.InvalidParameterError(
          f'{out} holds runs of task {record["task"]!r}, not {task_name!r}')
    finished.setdefault(run_key(record['params'], record['seed']), record)
  return finished


def _drop_torn_tail(path):
  """Truncates the file after its last newline: a torn line is the end of a killed write."""
  with open(path, 'rb+') as results:
    content = results.read()
    if not content.endswith(NEWLINE):
      results.truncate(content.rfind(NEWLINE) + 1)


def _whole_lines(content):
  """Returns the newline-terminated lines of `content`, without their newlines."""
  return content.split(NEWLINE)[:-1]


def _parse_line(path, number, line):
  try:
    record = json.loads(line)
  except ValueError:
    record = None
  if not isinstance(record, dict) or not RECORD_KEYS <= set(record):
    raise errors.InvalidParameterError(
        f'{path}, line {number}: not a sweep run record: {line[:80]!r}')
  return record


@contextlib.contextmanager
def _executor_or_local(executor):
  if executor is not None:
    yield executor
    return
  with local_executor() as pool:
    yield pool


@contextlib.contextmanager
def _writer(out):
  """Yields `write(record)`, appending one whole line per record to `out` (or nothing)."""
  if out is None:
    yield lambda record: None
    return
  descriptor = os.open(out, os.O_WRONLY | os.O_APPEND | os.O_CREAT, FILE_MODE)
  try:
    yield lambda record: _append(descriptor, out, record)
  finally:
    os.close(descriptor)


def _append(descriptor, out, record):
  line = json.dumps(record, allow_nan=False).encode() + NEWLINE
  written = os.write(descriptor, line)
  if written != len(line):
    raise OSError(f'{out}: wrote {written} of {len(line)} bytes of a result line')
  os.fsync(descriptor)


def _run_all(pool, task_name, runs, policy, progress):
  """Yields each run's record as it finishes.

  A run whose worker died is skipped, and once every other run has finished,
  errors.SweepInterruptedError reports it. Any other exception from a run propagates
  at once, and the runs not started are cancelled.
  """
  futures = [pool.submit(run_one, task_name, run.params, run.seed, policy) for run in runs]
  bar = progress(total=len(runs)) if progress is not None else None
  lost = []
  try:
    for future in concurrent.futures.as_completed(futures):
      try:
        record = future.result()
      except _worker_lost_errors() as error:
        lost.append(error)
        continue
      yield record
      if bar is not None:
        bar.update(1)
  finally:
    for future in futures:
      future.cancel()
    if bar is not None:
      bar.close()
  if lost:
    raise errors.SweepInterruptedError(
        f'{len(lost)} of {len(runs)} runs lost their worker'
        f' ({type(lost[0]).__name__}: {lost[0] or "no reason given"});'
        ' the finished runs are saved: resume the sweep to run the others')


def _worker_lost_errors():
  """Returns the exception types of a future whose worker died (not a bug of its run)."""
  lost = (concurrent.futures.BrokenExecutor, concurrent.futures.CancelledError)
  if 'distributed' in sys.modules:
    lost += (sys.modules['distributed'].KilledWorker,)
  return lost


def _record(task_name, params, seed, metrics, wall_time, error):
  """Returns a run's record, its params in their JSON form (tuples as lists), as stored."""
  return {'task': task_name, 'params': json.loads(json.dumps(params)), 'seed': seed,
          'metrics': metrics, 'wall_time': wall_time, 'error': error}
