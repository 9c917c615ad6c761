"""Sweeps: grid checks, run identity, identical results on any executor, results files,
kill and resume."""

import concurrent.futures
import contextlib
import dataclasses
import json
import os
import re
import signal
import subprocess
import sys
import time

import hypothesis
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import cli
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite.results import read_records
from cx4_suite.sweeps import dask_executor
from cx4_suite.sweeps import local_executor
from cx4_suite.sweeps import plan
from cx4_suite.sweeps import run_key
from cx4_suite.sweeps import run_one
from cx4_suite.sweeps import sweep
import conftest  # pylint: disable=wrong-import-order

# Short track episodes whose metrics differ between the grid's points.
GRID = {'kp': [800.0, 1600.0], 'v_max': [0.07, 0.12]}
EPISODES = 2
RUNS = 8  # 2 x 2 combinations x 2 seeds
FIELDS = {'task', 'params', 'seed', 'policy', 'metrics', 'episode_return', 'wall_time', 'error'}
HOLD_ACTION = conftest.HOME_ACTION  # the home pose, fingers closed
KILL_AFTER_LINES = 3  # results written before the sweep subprocess is killed
SUBPROCESS_TIMEOUT = 120.0  # s
ORPHAN_TIMEOUT = 5.0  # s for a killed sweep's workers and resource tracker to exit
# 40 `track` runs, a few seconds' work: still running when a test acts on it.
LONG_TRACK_GRID = 'kp=400,500,600,700,800,900,1000,1100'
LONG_TRACK_EPISODES = '5'


def _without_wall_time(records):
  return [{k: v for k, v in record.items() if k != 'wall_time'} for record in records]


def _lines(path):
  with open(path, 'rb') as results:
    return results.read().splitlines(keepends=True)


def _keys(records):
  return [run_key(record['params'], record['seed']) for record in records]


def _track_record(kp, seed):
  """A `track` run record as a sweep writes it, its metrics made up."""
  return {'task': 'track', 'params': {'kp': kp}, 'seed': seed,
          'metrics': {'success': True}, 'wall_time': 0.1, 'error': None}


def _untouched(path):
  """Returns what must not change about a file that is refused: its bytes and mtime."""
  return path.read_bytes(), path.stat().st_mtime_ns


def _age(path):
  """Sets an old mtime on `path`, so that any write to it would change its mtime."""
  os.utime(path, ns=(10**18, 10**18))


class RefusingExecutor(concurrent.futures.Executor):
  """An executor for sweeps that must not start any run; it does run the grid's checks."""

  def submit(self, fn, *args, **kwargs):
    if fn is run_one:
      raise AssertionError(f'a run was submitted: {args}')
    future = concurrent.futures.Future()
    try:
      future.set_result(fn(*args, **kwargs))
    except Exception as failure:  # pylint: disable=broad-except
      future.set_exception(failure)
    return future


class CountingExecutor(concurrent.futures.ThreadPoolExecutor):
  """A one-thread executor that counts the runs (not the grid's checks) submitted to it."""

  def __init__(self):
    super().__init__(max_workers=1)
    self.submitted = []

  def submit(self, fn, *args, **kwargs):
    if fn is run_one:
      self.submitted.append(args)
    return super().submit(fn, *args, **kwargs)


@dataclasses.dataclass(frozen=True)
class Gain:
  """A stand-in for a composer: a frozen value with to_dict(), here the arm's kp."""
  kp: float

  def to_dict(self):
    return {'composer': 'set_arm_kp', 'kp': self.kp}


def hold_start_pose(time_step):
  """A policy for `hold` that commands the start pose."""
  del time_step
  return HOLD_ACTION


class DieOnEpisode:
  """A `hold` policy that kills its worker when episode `fatal` (counted in a file) starts."""

  def __init__(self, counter_path, fatal):
    self.counter_path = counter_path
    self.fatal = fatal

  def __call__(self, time_step):
    if time_step.first():
      with open(self.counter_path, 'a', encoding='utf-8') as counter:
        counter.write('x')
      if os.path.getsize(self.counter_path) == self.fatal:
        os._exit(1)  # pylint: disable=protected-access
    return HOLD_ACTION


@pytest.fixture(scope='module')
def reference():
  """The grid's records computed in this process, one run at a time."""
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    return sweep('track', GRID, episodes=EPISODES, executor=executor)


def test_the_package_exports_the_sweep_function_and_the_module_is_a_plain_module():
  import inspect  # pylint: disable=import-outside-toplevel
  import types  # pylint: disable=import-outside-toplevel
  import cx4_suite  # pylint: disable=import-outside-toplevel
  from cx4_suite import sweep as exported  # pylint: disable=import-outside-toplevel
  from cx4_suite import sweeps  # pylint: disable=import-outside-toplevel
  assert exported is cx4_suite.sweep is sweeps.sweep is sweep
  assert inspect.isfunction(cx4_suite.sweep) and type(sweeps) is types.ModuleType
  assert list(inspect.signature(cx4_suite.sweep).parameters)[:3] == ['task_name', 'grid',
                                                                     'episodes']
  with pytest.raises(ModuleNotFoundError):
    import cx4_suite.sweep  # pylint: disable=import-outside-toplevel,unused-import
  assert cx4_suite.sweep is sweeps.sweep  # a failed import rebinds nothing


def test_plan_is_the_cartesian_product_times_seeds():
  runs = plan('track', GRID, episodes=EPISODES, seed=5)
  assert [(run.params, run.seed) for run in runs] == [
      ({'kp': k, 'v_max': v}, s)
      for k in (800.0, 1600.0) for v in (0.07, 0.12) for s in (5, 6)]


@pytest.mark.slow
def test_records_match_evaluate_and_have_the_documented_fields(reference):
  assert len(reference) == RUNS
  assert len({json.dumps(r['metrics'], sort_keys=True) for r in reference}) > 1
  for record in reference:
    assert set(record) == FIELDS
    assert record['task'] == 'track'
    assert record['error'] is None
    result, = evaluation.evaluate('track', record['params'], seed=record['seed'])
    assert record['metrics'] == result.metrics


@pytest.mark.slow
def test_tuple_values_are_stored_as_lists():
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    grid = {'object_xy': [(0.2, 0.28)], **{k: [v] for k, v in conftest.FAST_PICK_PLACE.items()}}
    record, = sweep('pick_place', grid, executor=executor)
  assert record['params'] == {'object_xy': [0.2, 0.28], **conftest.FAST_PICK_PLACE}
  assert record['error'] is None and record['metrics']['success']


@pytest.mark.slow
@pytest.mark.parametrize('workers', [1, 2])
def test_local_workers_give_the_same_records_as_one_process(reference, workers, tmp_path):
  out = tmp_path / 'runs.jsonl'
  with local_executor(workers) as executor:
    records = sweep('track', GRID, episodes=EPISODES, executor=executor, out=str(out))
  assert _without_wall_time(records) == _without_wall_time(reference)
  stored = read_records(str(out))
  assert sorted(_keys(stored)) == sorted(_keys(reference))
  by_key = dict(zip(_keys(stored), stored))
  assert _without_wall_time(by_key[key] for key in _keys(reference)) == _without_wall_time(
      reference)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_records(reference, tmp_path, capsys):
  distributed = pytest.importorskip('distributed')
  out = tmp_path / 'dask.jsonl'
  with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                host='127.0.0.1', dashboard_address=None) as cluster:
    with distributed.Client(cluster) as client:
      records = sweep('track', GRID, episodes=EPISODES, executor=client.get_executor(),
                      out=str(out))
    with dask_executor(cluster.scheduler_address) as executor:
      again = sweep('track', GRID, episodes=EPISODES, executor=executor)
    status = cli.main(['sweep', 'track', '--grid', 'kp=1600', '--episodes', '2',
                       '--scheduler', cluster.scheduler_address,
                       '--out', str(tmp_path / 'cli.jsonl')])
  assert _without_wall_time(records) == _without_wall_time(reference)
  assert _without_wall_time(again) == _without_wall_time(reference)
  assert len(_lines(out)) == RUNS
  assert status == 0
  assert len(_lines(tmp_path / 'cli.jsonl')) == 2
  assert '2 runs (0 with an error)' in capsys.readouterr().out


@pytest.mark.slow
def test_dask_tasks_of_several_runs_give_the_records_of_one_process(tmp_path):
  """24 runs: the first Dask tasks carry 3 and 2 runs (sweeps.DASK_TASK_SPLIT)."""
  distributed = pytest.importorskip('distributed')
  grid = {'kp': [400.0, 500.0, 600.0, 700.0, 800.0, 900.0, 1000.0, 1100.0]}
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    alone = sweep('track', grid, episodes=3, executor=executor)
  with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                host='127.0.0.1', dashboard_address=None) as cluster:
    with distributed.Client(cluster) as client:
      records = sweep('track', grid, episodes=3, executor=client.get_executor(),
                      out=str(tmp_path / 'dask.jsonl'))
  assert _without_wall_time(records) == _without_wall_time(alone)
  assert sorted(_keys(read_records(str(tmp_path / 'dask.jsonl')))) == sorted(_keys(alone))


@pytest.mark.parametrize('grid, error, message', [
    ({'speed': [1.0]}, errors.UnknownParameterError,
     r"no parameter 'speed'; tunable parameters: profile, grasp, controller"),
    ({'random': [1, 2]}, errors.InvalidParameterError, "'random' cannot be a grid key"),
    ({'environment_kwargs': [{}]}, errors.InvalidParameterError, 'cannot be a grid key'),
    ({'v_max': []}, errors.InvalidParameterError, r"grid\['v_max'\] must be a non-empty list"),
    ({'v_max': 0.1}, errors.InvalidParameterError, 'non-empty list of values, got 0.1'),
    ({'v_max': [0.1, 0.1]}, errors.InvalidParameterError, 'lists 0.1 more than once'),
    ({'v_max': [0.1, float('nan')]}, errors.InvalidParameterError, 'must be a finite number'),
    ({'v_max': [0.1, 5.0]}, errors.InvalidParameterError,
     r'v_max must be a finite number in \[0.01, 2\], got 5.0'),
    ({'kp': [100.0, -1.0]}, errors.InvalidParameterError, 'kp must be .* got -1.0'),
    ({'controller': ['scripted', 'magic']}, errors.InvalidParameterError,
     r"controller must be one of 'scripted', 'agent', got 'magic'"),
    ({'time_limit': [10.0]}, errors.InvalidParameterError,
     'time_limit = 10 s is shorter than the plan'),
    ({'goal': [(3.0, 0.0, 0.0)]}, ValueError, 'goal'),
    (['v_max'], errors.InvalidParameterError, 'grid must be a dict'),
])
def test_invalid_grids_fail_before_any_run(grid, error, message, tmp_path):
  out = tmp_path / 'runs.jsonl'
  with pytest.raises(error, match=message):
    sweep('pick_place', grid, executor=RefusingExecutor(), out=str(out))
  assert not out.exists()


@pytest.mark.parametrize('kwargs, message', [
    ({'episodes': 0}, 'episodes must be an integer >= 1 and at most 4294967296, got 0'),
    ({'seed': -3}, 'seed must be an integer .* got -3'),
    ({'resume': True}, 'resume=True needs an out file'),
])
def test_invalid_sweep_arguments_fail_before_any_run(kwargs, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    sweep('pick_place', {}, executor=RefusingExecutor(), **kwargs)


def test_agent_task_needs_a_policy_and_scripted_task_refuses_one():
  with pytest.raises(errors.InvalidParameterError, match=r"'hold' takes an action of shape"):
    sweep('hold', {}, executor=RefusingExecutor())
  with pytest.raises(errors.InvalidParameterError, match="'pick_place' is scripted"):
    sweep('pick_place', {}, executor=RefusingExecutor(), policy=hold_start_pose)


def test_unknown_task_fails_before_any_run():
  with pytest.raises(errors.UnknownNameError, match="'pick'.*available: pick_place"):
    sweep('pick', {}, executor=RefusingExecutor())


@pytest.mark.slow
def test_agent_sweep_runs_its_policy_in_workers():
  with local_executor(2) as executor:
    records = sweep('hold', {'kp': [400.0, 800.0]}, episodes=2, executor=executor,
                    policy=hold_start_pose)
  assert [r['params']['kp'] for r in records] == [400.0, 400.0, 800.0, 800.0]
  assert all(r['error'] is None and r['metrics']['success'] for r in records)


@pytest.mark.slow
def test_resume_runs_only_the_missing_runs_and_drops_a_torn_line(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  kept = b''.join(json.dumps(r).encode() + b'\n' for r in reference[:3])
  out.write_bytes(kept + json.dumps(reference[3]).encode()[:25])  # a killed writer's torn line
  executor = CountingExecutor()
  with executor:
    records = sweep('track', GRID, episodes=EPISODES, executor=executor, out=str(out),
                    resume=True)
  assert len(executor.submitted) == RUNS - 3
  assert _without_wall_time(records) == _without_wall_time(reference)
  content = out.read_bytes()
  assert content.startswith(kept)
  assert sorted(_keys(read_records(str(out)))) == sorted(_keys(reference))
  assert len(_lines(out)) == RUNS


def test_resume_of_a_finished_sweep_runs_nothing(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(''.join(json.dumps(r) + '\n' for r in reference))
  records = sweep('track', GRID, episodes=EPISODES, executor=RefusingExecutor(),
                  out=str(out), resume=True)
  assert records == reference


def test_existing_results_need_resume(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(reference[0]) + '\n')
  with pytest.raises(errors.InvalidParameterError, match='already holds results'):
    sweep('track', GRID, executor=RefusingExecutor(), out=str(out))


def test_resume_refuses_a_file_of_another_task_and_leaves_it(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(dict(reference[0], task='hold')) + '\n')
  _age(out)
  before = _untouched(out)
  with pytest.raises(errors.InvalidParameterError,
                     match="line 1: a run of task 'hold': expected only runs of task"
                           " 'track'"):
    sweep('track', GRID, executor=RefusingExecutor(), out=str(out), resume=True)
  assert _untouched(out) == before


def test_resume_refuses_a_line_that_is_not_a_record_and_leaves_the_file(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(reference[0]) + '\n[1, 2]\n' + json.dumps(reference[1])[:20])
  _age(out)
  before = _untouched(out)
  with pytest.raises(errors.InvalidParameterError, match='line 2: not a sweep run record'):
    sweep('track', GRID, executor=RefusingExecutor(), out=str(out), resume=True)
  assert _untouched(out) == before


def test_resume_keeps_a_last_record_without_its_newline_exactly_once(tmp_path):
  out = tmp_path / 'runs.jsonl'
  first, second = (json.dumps(_track_record(800.0, seed)).encode() for seed in (0, 1))
  out.write_bytes(first + b'\n' + second)  # killed between the line and its fsync's report
  executor = CountingExecutor()
  with executor:
    records = sweep('track', {'kp': [800.0]}, episodes=3, executor=executor, out=str(out),
                    resume=True)
  assert [args[2] for args in executor.submitted] == [2]
  assert [r['seed'] for r in records] == [0, 1, 2]
  lines = _lines(out)
  assert lines[:2] == [first + b'\n', second + b'\n'] and len(lines) == 3
  assert lines[2].endswith(b'\n')
  assert [r['seed'] for r in read_records(str(out))] == [0, 1, 2]


@pytest.mark.parametrize('values', [[1600, 1600.0], [np.int64(800), 800.0, np.float64(900)],
                                    [[1, (2.0, 3)], [1.0, [2, 3.0]]],
                                    [Gain(800), {'composer': 'set_arm_kp', 'kp': 800.0}]])
def test_a_grid_listing_one_number_as_int_and_float_is_refused(values):
  with pytest.raises(errors.InvalidParameterError, match=r"grid\['kp'\] lists .* more than once"):
    sweep('track', {'kp': values}, executor=RefusingExecutor())


def test_run_keys_compare_numbers_as_floats_but_not_bools():
  params = {'kp': np.int64(800), 'xy': (1, np.float32(0.5)), 'scene': [Gain(2)],
            'nested': {'b': 1, 'a': [True]}}
  same = {'nested': {'a': [True], 'b': 1.0}, 'scene': [{'kp': 2.0, 'composer': 'set_arm_kp'}],
          'xy': [1.0, 0.5], 'kp': 800.0}
  assert run_key(params, np.int64(3)) == run_key(same, 3) == run_key(same, 3.0)
  assert run_key({'kp': True}, 0) != run_key({'kp': 1}, 0)
  assert run_key({'kp': [False]}, 0) != run_key({'kp': [0.0]}, 0)
  assert run_key({'kp': 800}, 0) != run_key({'kp': 800}, 1)


def test_resume_finds_a_run_whatever_the_type_of_its_numbers(tmp_path):
  out = tmp_path / 'runs.jsonl'
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    first, = sweep('track', {'kp': [800]}, executor=executor, out=str(out))
  for value in (800.0, np.int64(800), np.float64(800)):
    records = sweep('track', {'kp': [value]}, executor=RefusingExecutor(), out=str(out),
                    resume=True)
    assert records == [first]
  assert len(_lines(out)) == 1


@pytest.mark.slow
def test_values_with_to_dict_are_stored_as_their_dicts(monkeypatch, tmp_path):
  load = evaluation.load

  def load_with_gains(task_name, task_kwargs, seed):
    kwargs = {key: value.kp if isinstance(value, Gain) else value
              for key, value in task_kwargs.items()}
    return load(task_name, kwargs, seed)
  monkeypatch.setattr(evaluation, 'load', load_with_gains)
  out = tmp_path / 'runs.jsonl'
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    records = sweep('track', {'kp': [Gain(800), Gain(1600.0)]}, executor=executor,
                    out=str(out))
  stored = [{'composer': 'set_arm_kp', 'kp': 800}, {'composer': 'set_arm_kp', 'kp': 1600.0}]
  assert [r['params']['kp'] for r in records] == stored
  assert [r['params']['kp'] for r in read_records(str(out))] == stored
  assert records[0]['metrics'] != records[1]['metrics']
  again = sweep('track', {'kp': [Gain(1600), Gain(800.0)]}, executor=RefusingExecutor(),
                out=str(out), resume=True)
  assert again == records[::-1]


@pytest.mark.slow
def test_numpy_integers_serve_as_seed_episodes_and_workers():
  with local_executor(np.int64(1)) as executor:
    records = sweep('track', {}, episodes=np.int64(2), seed=np.int32(3), executor=executor)
  assert [r['seed'] for r in records] == [3, 4]
  assert all(type(r['seed']) is int and r['error'] is None for r in records)


@pytest.mark.parametrize('where, reason', [
    ('missing/runs.jsonl', ': cannot write there (No such file or directory): expected a file'
                           ' in an existing, writable folder'),
    ('.', ' is a folder, not a regular file')])
def test_an_out_that_cannot_be_written_fails_before_any_run(where, reason, tmp_path):
  out = tmp_path / where
  with pytest.raises(errors.InvalidParameterError,
                     match=re.escape(f'out {out}{reason}')):
    sweep('track', {'kp': [800.0]}, executor=RefusingExecutor(), out=str(out))
  assert not (tmp_path / 'missing').exists()


@pytest.mark.slow
def test_divergence_is_recorded_and_the_sweep_goes_on(monkeypatch, tmp_path):
  load = evaluation.load

  def load_diverging_stiff_arm(task_name, task_kwargs, seed):
    env = load(task_name, task_kwargs, seed)
    if task_kwargs.get('kp') == 900.0:
      initialize = env.task.initialize_episode

      def initialize_then_explode(physics):
        initialize(physics)
        physics.data.qvel[:] = 1e10
      env.task.initialize_episode = initialize_then_explode
    return env
  monkeypatch.setattr(evaluation, 'load', load_diverging_stiff_arm)
  out = tmp_path / 'runs.jsonl'
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    records = sweep('hold', {'kp': [700.0, 900.0, 1000.0], 'time_limit': [0.2]},
                    executor=executor, out=str(out), policy=hold_start_pose)
  assert [r['error'] is None for r in records] == [True, False, True]
  assert records[1]['error'].startswith('PhysicsError: Physics state is invalid')
  assert records[1]['metrics'] == {'success': False}
  assert sorted(_keys(read_records(str(out)))) == sorted(_keys(records))


@pytest.mark.slow
def test_a_dead_worker_interrupts_the_sweep_and_resume_finishes_it(tmp_path):
  out = tmp_path / 'runs.jsonl'
  policy = DieOnEpisode(str(tmp_path / 'episodes'), fatal=3)
  grid = {'kp': [500.0, 600.0, 700.0], 'time_limit': [0.1]}
  with local_executor(1) as executor:
    with pytest.raises(errors.SweepInterruptedError, match='4 of 6 runs lost their worker'):
      sweep('hold', grid, episodes=2, executor=executor, out=str(out), policy=policy)
  assert len(_lines(out)) == 2
  with local_executor(1) as executor:
    records = sweep('hold', grid, episodes=2, executor=executor, out=str(out), resume=True,
                    policy=policy)
  assert all(r['error'] is None for r in records)
  assert sorted(_keys(read_records(str(out)))) == sorted(_keys(records))
  assert len(_lines(out)) == 6


def _sweep_command(out, *extra):
  return [sys.executable, '-m', 'cx4_suite.cli', 'sweep', 'track',
          '--grid', 'kp=800,1000,1200,1400,1600', '--grid', 'v_max=0.07,0.12',
          '--episodes', '2', '--workers', '1', '--out', str(out), *extra]


def _wait_for_lines(process, out, count):
  deadline = time.monotonic() + SUBPROCESS_TIMEOUT
  while time.monotonic() < deadline and process.poll() is None:
    if out.exists() and out.read_bytes().count(b'\n') >= count:
      return
    time.sleep(0.005)
  raise AssertionError(f'the sweep ended or stalled before writing {count} lines')


@pytest.mark.slow
def test_a_sweep_killed_mid_run_resumes_with_every_run_exactly_once(tmp_path):
  out = tmp_path / 'runs.jsonl'
  total = 20  # 5 x 2 values x 2 seeds
  # Its own session, so that SIGKILL to its process group also ends its workers.
  process = subprocess.Popen(_sweep_command(out), cwd=tmp_path, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
  try:
    _wait_for_lines(process, out, KILL_AFTER_LINES)
  finally:
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
  assert process.returncode == -signal.SIGKILL
  before = out.read_bytes()
  finished = before[:before.rfind(b'\n') + 1]
  assert KILL_AFTER_LINES <= finished.count(b'\n') < total

  resumed = subprocess.run(_sweep_command(out, '--resume'), cwd=tmp_path, capture_output=True,
                           text=True, timeout=SUBPROCESS_TIMEOUT, check=False)
  assert resumed.returncode == 0, resumed.stderr
  assert f'{total} runs (0 with an error)' in resumed.stdout
  after = out.read_bytes()
  assert after.startswith(finished)
  keys = _keys(read_records(str(out)))
  assert len(keys) == total == after.count(b'\n')
  assert len(set(keys)) == total


def _long_track_command(out, *extra):
  return [sys.executable, '-m', 'cx4_suite.cli', 'sweep', 'track', '--grid', LONG_TRACK_GRID,
          '--episodes', LONG_TRACK_EPISODES, '--out', str(out), *extra]


@contextlib.contextmanager
def _sweep_process(command, cwd):
  """Yields the running sweep command, in its own session; kills its whole group after."""
  process = subprocess.Popen(command, cwd=cwd, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
  try:
    yield process
  finally:
    with contextlib.suppress(ProcessLookupError):
      os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    process.stderr.close()


@pytest.mark.slow
def test_a_second_cli_sweep_on_the_same_file_refuses_at_once(tmp_path):
  out = tmp_path / 'runs.jsonl'
  with _sweep_process(_long_track_command(out, '--workers', '1'), tmp_path) as first:
    _wait_for_lines(first, out, 1)
    second = subprocess.run(_long_track_command(out, '--workers', '1', '--resume'),
                            cwd=tmp_path, capture_output=True, text=True,
                            timeout=SUBPROCESS_TIMEOUT, check=False)
    first_running = first.poll() is None
  assert second.returncode == 1 and second.stdout == ''
  assert second.stderr == (f'cx4-suite: error: {out} is in use by another sweep: wait for it'
                           ' to end, or choose another file\n')
  assert first_running, 'the first sweep ended before the second one tried'
  keys = _keys(read_records(str(out)))
  assert len(set(keys)) == len(keys)


def _children(pid):
  """Returns {pid: command line} of the live child processes of `pid`."""
  children = {}
  for entry in os.listdir('/proc'):
    if entry.isdigit() and _parent_and_state(entry)[0] == pid:
      with contextlib.suppress(OSError):
        with open(f'/proc/{entry}/cmdline', 'rb') as cmdline:
          children[int(entry)] = cmdline.read().replace(b'\0', b' ').decode()
  return children


def _parent_and_state(pid):
  """Returns (parent pid, state letter) of a process, or (None, None) if it is gone."""
  try:
    with open(f'/proc/{pid}/stat', encoding='utf-8') as stat:
      fields = stat.read().rpartition(')')[2].split()
  except OSError:
    return None, None
  return int(fields[1]), fields[0]


def _alive(pid):
  return _parent_and_state(pid)[1] not in (None, 'Z')  # a zombie has exited


def _wait_for_helpers(process, workers):
  """Returns {pid: command line} of the sweep's workers and resource tracker once all run."""
  deadline = time.monotonic() + SUBPROCESS_TIMEOUT
  while time.monotonic() < deadline and process.poll() is None:
    helpers = _children(process.pid)
    commands = list(helpers.values())
    if (sum('spawn_main' in command for command in commands) == workers
        and any('resource_tracker' in command for command in commands)):
      return helpers
    time.sleep(0.01)
  raise AssertionError(f'the sweep ended or stalled before starting {workers} workers')


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='lists processes in /proc')
def test_killing_a_cli_sweep_ends_its_workers_and_resource_tracker(tmp_path):
  out = tmp_path / 'runs.jsonl'
  with _sweep_process(_long_track_command(out, '--workers', '2'), tmp_path) as process:
    _wait_for_lines(process, out, 1)
    helpers = _wait_for_helpers(process, workers=2)
    process.kill()  # SIGKILL: the sweep cannot clean up
    process.wait()
    deadline = time.monotonic() + ORPHAN_TIMEOUT
    while time.monotonic() < deadline and any(_alive(pid) for pid in helpers):
      time.sleep(0.05)
    assert [command for pid, command in helpers.items() if _alive(pid)] == []


def test_a_policy_that_cannot_reach_the_workers_is_refused_before_any_run(tmp_path):
  out = tmp_path / 'runs.jsonl'
  with local_executor(1) as executor:
    with pytest.raises(errors.InvalidParameterError,
                       match="cannot be sent to the sweep's worker processes.*or 'expert'"):
      sweep('hold', {}, executor=executor, policy=lambda time_step: HOLD_ACTION, out=str(out))
  assert not out.exists()


def test_the_expert_of_a_task_without_one_is_refused_before_any_run(tmp_path):

  class _Counting(concurrent.futures.ThreadPoolExecutor):
    submitted = 0

    def submit(self, function, *args, **kwargs):
      _Counting.submitted += function is run_one
      return super().submit(function, *args, **kwargs)

  out = tmp_path / 'runs.jsonl'
  with _Counting(1) as executor:
    with pytest.raises(errors.UnknownNameError, match='no expert'):
      sweep('hold', {'time_limit': [0.1, 0.2]}, executor=executor, policy='expert',
            out=str(out))
  assert _Counting.submitted == 0  # no run started
  assert not out.exists()


def test_an_out_that_links_to_a_file_not_yet_made_creates_the_file(tmp_path):
  link, target = tmp_path / 'runs.jsonl', tmp_path / 'results' / 'track.jsonl'
  target.parent.mkdir()
  link.symlink_to(target)
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    records = sweep('track', {'kp': [800.0]}, executor=executor, out=str(link))
  assert link.is_symlink()
  assert read_records(str(target)) == records and len(records) == 1


def full_speed(time_step):
  """A `reach` policy: every joint to its upper limit, the fingers fully open."""
  del time_step
  return np.ones(7)


REACH_GRID = {'time_limit': [0.1, 0.2]}


@pytest.mark.slow
def test_records_name_their_policy_and_a_resume_with_another_policy_reuses_none_of_its_runs(
    tmp_path):
  out = tmp_path / 'runs.jsonl'
  name = f'{full_speed.__module__}:full_speed'
  first, second = CountingExecutor(), CountingExecutor()
  with first:
    ones = sweep('reach', REACH_GRID, episodes=2, executor=first, out=str(out),
                 policy=full_speed)
  with second:
    expert = sweep('reach', REACH_GRID, episodes=2, executor=second, out=str(out),
                   resume=True, policy='expert')
  assert len(first.submitted) == len(second.submitted) == 4
  assert [r['policy'] for r in ones] == [name] * 4
  assert [r['policy'] for r in expert] == ['expert'] * 4
  assert [r['episode_return'] for r in expert] != [r['episode_return'] for r in ones]
  assert read_records(str(out)) == ones + expert  # both policies' runs kept, in run order
  again = sweep('reach', REACH_GRID, episodes=2, executor=RefusingExecutor(), out=str(out),
                resume=True, policy=full_speed)
  assert again == ones
  assert run_key({}, 0, name) != run_key({}, 0, 'expert') != run_key({}, 0)


def test_a_record_without_a_policy_is_a_scripted_run_and_resumes(tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(_track_record(800.0, 0)) + '\n')  # written before policies were kept
  record, = sweep('track', {'kp': [800.0]}, executor=RefusingExecutor(), out=str(out),
                  resume=True)
  assert record == _track_record(800.0, 0)


def test_a_composer_and_its_dict_are_one_grid_value():
  damping = composers.set_joint_damping(2.0)
  for same in ({'composer': 'set_joint_damping', 'damping': 2},
               damping.to_dict(), {'damping': 2.0, 'composer': 'set_joint_damping',
                                   'joints': list(damping.joints)}):
    assert run_key({'scene': [damping]}, 0) == run_key({'scene': [same]}, 0)
    with pytest.raises(errors.InvalidParameterError,
                       match=r"^grid\['scene'\] lists .* more than once$"):
      sweep('track', {'scene': [[damping], [same]]}, executor=RefusingExecutor())
  other = {'composer': 'set_joint_damping', 'damping': 2, 'joints': ['joint_j1']}
  assert run_key({'scene': [damping]}, 0) != run_key({'scene': [other]}, 0)
  bad = {'composer': 'set_joint_damping', 'damping': -1}  # left to the task to refuse
  assert run_key({'scene': [bad]}, 0) != run_key({'scene': [damping]}, 0)


def test_resume_finds_a_scene_run_stored_as_a_short_composer_dict(tmp_path):
  out = tmp_path / 'runs.jsonl'
  stored = dict(_track_record(800.0, 0), params={
      'scene': [{'composer': 'set_joint_damping', 'damping': 2}]})
  out.write_text(json.dumps(stored) + '\n')
  record, = sweep('track', {'scene': [[composers.set_joint_damping(2.0)]]},
                  executor=RefusingExecutor(), out=str(out), resume=True)
  assert record == stored


class _NotAnExecutor:
  """Has `map` but no `submit`: a sweep's runs would fail on it after its checks."""

  def map(self, *args, **kwargs):
    raise AssertionError(f'the grid was checked on it: {args} {kwargs}')


@pytest.mark.parametrize('kwargs, message', [
    ({'policy': 42}, "policy must be a callable policy(time_step) -> action, 'expert' or None,"
                     ' got 42'),
    ({'policy': [hold_start_pose]}, 'policy must be a callable'),
    ({'executor': 'local'}, "executor must be a concurrent.futures.Executor (local_executor(),"
                            " a Dask client's get_executor()) or None for a local process pool,"
                            " got 'local'"),
    ({'executor': _NotAnExecutor()}, 'executor must be a concurrent.futures.Executor'),
    ({'progress': 3}, 'progress must be a callable progress(total=n), such as tqdm.tqdm, or'
                      ' None, got 3'),
    ({'out': 3}, 'out must be the path of a results file or None, got 3'),
])
def test_a_bad_policy_executor_progress_or_out_is_refused_naming_it_before_any_run(
    kwargs, message, tmp_path, monkeypatch):
  monkeypatch.chdir(tmp_path)
  kwargs = {'executor': RefusingExecutor(), 'out': 'runs.jsonl', **kwargs}
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}'):
    sweep('hold', {'time_limit': [0.1]}, **kwargs)
  assert os.listdir(tmp_path) == []


def names_an_argument(message, names):
  """Whether `message` is about one of `names`: begins with it ('kp must be', 'scene[0]: ...')
  or quotes it ("no parameter 'speed'", "grid['kp'] lists")."""
  return any(message.startswith((f'{name} ', f'{name}[')) or repr(name) in message
             for name in names)


GRID_PROPERTY = hypothesis.settings(max_examples=40, deadline=None, derandomize=True,
                                    database=None,
                                    suppress_health_check=list(hypothesis.HealthCheck))
TRACK_KEYS = ('kp', 'v_max', 'profile', 'a_max', 'j_max', 'scene')
grid_values = st.one_of(
    st.sampled_from([800, 800.0, 1600.0, 0.07, 0.12, 'trapezoid', 'scurve', 'magic', -1, 0,
                     10**400, -2**1100, float('nan'), float('inf'), True, None, (0.1, 0.2),
                     [], [composers.set_joint_damping(2.0)],
                     [{'composer': 'set_joint_damping', 'damping': 2}],
                     [{'composer': 'set_gravity'}], [{'composer': 'set_arm_kp', 'kp': 'x'}],
                     {'composer': 'set_arm_kp', 'kp': 800}, b'800', 1j, object()]),
    st.floats(allow_nan=False, width=32), st.integers(-10**6, 10**6), st.text(max_size=4))
grids = st.dictionaries(
    st.sampled_from(TRACK_KEYS * 3 + ('speed', 'random', 'seed', 'environment_kwargs', '')),
    st.sampled_from([True] * 9 + [False]).flatmap(  # mostly a list of values
        lambda usual: st.lists(grid_values, min_size=1, max_size=2) if usual else st.one_of(
            st.just([]), grid_values)), max_size=2)


@pytest.mark.slow
@GRID_PROPERTY
@hypothesis.given(grid=grids,
                  episodes=st.sampled_from([1] * 6 + [2, 0, -1, 1.5, True, 10**400]),
                  seed=st.sampled_from([0] * 6 + [7, -1, 2**40, 'x', None]))
def test_property_a_grid_plans_or_is_refused_naming_an_argument(grid, episodes, seed):
  try:
    runs = plan('track', grid, episodes=episodes, seed=seed)
  except errors.Cx4Error as error:
    assert names_an_argument(str(error), [*grid, 'grid', 'episodes', 'seed']), str(error)
    return
  assert len(runs) == len(set(run.key for run in runs)) == episodes * int(
      np.prod([len(values) for values in grid.values()]))
