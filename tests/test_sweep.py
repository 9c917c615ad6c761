"""Sweeps: grid checks, identical results on any executor, atomic results files, kill and resume."""

import concurrent.futures
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cx4_suite import cli
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import model
from cx4_suite.sweep import dask_executor
from cx4_suite.sweep import local_executor
from cx4_suite.sweep import plan
from cx4_suite.sweep import read_records
from cx4_suite.sweep import run_key
from cx4_suite.sweep import run_one
from cx4_suite.sweep import sweep

# Short pick_place episodes whose metrics differ between the grid's points.
GRID = {'v_max': [0.07, 0.1], 'time_limit': [2.0, 4.0]}
EPISODES = 2
RUNS = 8  # 2 x 2 combinations x 2 seeds
FIELDS = {'task', 'params', 'seed', 'metrics', 'wall_time', 'error'}
HOLD_ACTION = np.array(model.START_POSE + (0.0, 0.0))
KILL_AFTER_LINES = 3  # results written before the sweep subprocess is killed
SUBPROCESS_TIMEOUT = 120.0  # s


def _without_wall_time(records):
  return [{k: v for k, v in record.items() if k != 'wall_time'} for record in records]


def _lines(path):
  with open(path, 'rb') as results:
    return results.read().splitlines(keepends=True)


def _keys(records):
  return [run_key(record['params'], record['seed']) for record in records]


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
    return sweep('pick_place', GRID, episodes=EPISODES, executor=executor)


def test_plan_is_the_cartesian_product_times_seeds():
  runs = plan('pick_place', GRID, episodes=EPISODES, seed=5)
  assert [(run.params, run.seed) for run in runs] == [
      ({'v_max': v, 'time_limit': t}, s)
      for v in (0.07, 0.1) for t in (2.0, 4.0) for s in (5, 6)]


def test_records_match_evaluate_and_have_the_documented_fields(reference):
  assert len(reference) == RUNS
  assert len({json.dumps(r['metrics'], sort_keys=True) for r in reference}) > 1
  for record in reference:
    assert set(record) == FIELDS
    assert record['task'] == 'pick_place'
    assert record['error'] is None
    result, = evaluation.evaluate('pick_place', record['params'], seed=record['seed'])
    assert record['metrics'] == result.metrics


def test_tuple_values_are_stored_as_lists():
  with concurrent.futures.ThreadPoolExecutor(max_workers=1) as executor:
    record, = sweep('pick_place', {'object_xy': [(0.2, 0.28)], 'time_limit': [0.1]},
                    executor=executor)
  assert record['params'] == {'object_xy': [0.2, 0.28], 'time_limit': 0.1}


@pytest.mark.parametrize('workers', [1, 2])
def test_local_workers_give_the_same_records_as_one_process(reference, workers, tmp_path):
  out = tmp_path / 'runs.jsonl'
  with local_executor(workers) as executor:
    records = sweep('pick_place', GRID, episodes=EPISODES, executor=executor, out=str(out))
  assert _without_wall_time(records) == _without_wall_time(reference)
  stored = read_records(str(out))
  assert sorted(_keys(stored)) == sorted(_keys(reference))
  by_key = dict(zip(_keys(stored), stored))
  assert _without_wall_time(by_key[key] for key in _keys(reference)) == _without_wall_time(
      reference)


def test_dask_local_cluster_gives_the_same_records(reference, tmp_path, capsys):
  distributed = pytest.importorskip('distributed')
  out = tmp_path / 'dask.jsonl'
  with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                host='127.0.0.1', dashboard_address=None) as cluster:
    with distributed.Client(cluster) as client:
      records = sweep('pick_place', GRID, episodes=EPISODES, executor=client.get_executor(),
                      out=str(out))
    with dask_executor(cluster.scheduler_address) as executor:
      again = sweep('pick_place', GRID, episodes=EPISODES, executor=executor)
    status = cli.main(['sweep', 'pick_place', '--grid', 'time_limit=1.0', '--episodes', '2',
                       '--scheduler', cluster.scheduler_address,
                       '--out', str(tmp_path / 'cli.jsonl')])
  assert _without_wall_time(records) == _without_wall_time(reference)
  assert _without_wall_time(again) == _without_wall_time(reference)
  assert len(_lines(out)) == RUNS
  assert status == 0
  assert len(_lines(tmp_path / 'cli.jsonl')) == 2
  assert '2 runs (0 with an error)' in capsys.readouterr().out


@pytest.mark.parametrize('grid, error, message', [
    ({'speed': [1.0]}, errors.UnknownParameterError,
     r"no parameter 'speed'; tunable parameters: object_half, object_xy"),
    ({'random': [1, 2]}, errors.InvalidParameterError, "'random' cannot be a grid key"),
    ({'environment_kwargs': [{}]}, errors.InvalidParameterError, 'cannot be a grid key'),
    ({'v_max': []}, errors.InvalidParameterError, r"grid\['v_max'\] must be a non-empty list"),
    ({'v_max': 0.1}, errors.InvalidParameterError, 'non-empty list of values, got 0.1'),
    ({'v_max': [0.1, 0.1]}, errors.InvalidParameterError, 'lists 0.1 more than once'),
    ({'v_max': [0.1, float('nan')]}, errors.InvalidParameterError, 'must be a finite number'),
    ({'v_max': [0.1, 5.0]}, errors.InvalidParameterError,
     r'v_max must be a finite number in \(0, 2\], got 5.0'),
    ({'kp': [100.0, -1.0]}, errors.InvalidParameterError, 'kp must be .* got -1.0'),
    ({'controller': ['scripted', 'magic']}, errors.InvalidParameterError,
     r"controller must be one of \['agent', 'scripted'\], got 'magic'"),
    ({'goal': [(3.0, 0.0, 0.0)]}, ValueError, 'goal'),
    (['v_max'], errors.InvalidParameterError, 'grid must be a dict'),
])
def test_invalid_grids_fail_before_any_run(grid, error, message, tmp_path):
  out = tmp_path / 'runs.jsonl'
  with pytest.raises(error, match=message):
    sweep('pick_place', grid, executor=RefusingExecutor(), out=str(out))
  assert not out.exists()


@pytest.mark.parametrize('kwargs, message', [
    ({'episodes': 0}, 'episodes must be an integer >= 1, got 0'),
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


def test_agent_sweep_runs_its_policy_in_workers():
  with local_executor(2) as executor:
    records = sweep('hold', {'kp': [400.0, 800.0]}, episodes=2, executor=executor,
                    policy=hold_start_pose)
  assert [r['params']['kp'] for r in records] == [400.0, 400.0, 800.0, 800.0]
  assert all(r['error'] is None and r['metrics']['success'] for r in records)


def test_resume_runs_only_the_missing_runs_and_drops_a_torn_line(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  kept = b''.join(json.dumps(r).encode() + b'\n' for r in reference[:3])
  out.write_bytes(kept + json.dumps(reference[3]).encode()[:25])  # a killed writer's torn line
  executor = CountingExecutor()
  with executor:
    records = sweep('pick_place', GRID, episodes=EPISODES, executor=executor, out=str(out),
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
  records = sweep('pick_place', GRID, episodes=EPISODES, executor=RefusingExecutor(),
                  out=str(out), resume=True)
  assert records == reference


def test_read_records_ignores_a_torn_last_line(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(reference[0]) + '\n' + '{"task": "pick_pl')
  assert read_records(str(out)) == [reference[0]]


def test_existing_results_need_resume(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(reference[0]) + '\n')
  with pytest.raises(errors.InvalidParameterError, match='already holds results'):
    sweep('pick_place', GRID, executor=RefusingExecutor(), out=str(out))


def test_resume_refuses_a_file_of_another_task(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(dict(reference[0], task='hold')) + '\n')
  with pytest.raises(errors.InvalidParameterError, match="runs of task 'hold', not 'pick_place'"):
    sweep('pick_place', GRID, executor=RefusingExecutor(), out=str(out), resume=True)


def test_resume_refuses_a_line_that_is_not_a_record(reference, tmp_path):
  out = tmp_path / 'runs.jsonl'
  out.write_text(json.dumps(reference[0]) + '\n[1, 2]\n')
  with pytest.raises(errors.InvalidParameterError, match='line 2: not a sweep run record'):
    sweep('pick_place', GRID, executor=RefusingExecutor(), out=str(out), resume=True)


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
  return [sys.executable, '-m', 'cx4_suite.cli', 'sweep', 'pick_place',
          '--grid', 'v_max=0.06,0.07,0.08,0.09,0.1', '--grid', 'time_limit=4.0',
          '--episodes', '3', '--workers', '1', '--out', str(out), *extra]


def _wait_for_lines(process, out, count):
  deadline = time.monotonic() + SUBPROCESS_TIMEOUT
  while time.monotonic() < deadline and process.poll() is None:
    if out.exists() and out.read_bytes().count(b'\n') >= count:
      return
    time.sleep(0.005)
  raise AssertionError(f'the sweep ended or stalled before writing {count} lines')


def test_a_sweep_killed_mid_run_resumes_with_every_run_exactly_once(tmp_path):
  out = tmp_path / 'runs.jsonl'
  total = 15  # 5 values x 3 seeds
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
