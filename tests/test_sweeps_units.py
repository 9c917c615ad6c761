"""The sweep's parts at their edges, in this process: run records field by field, the runs
handed out a batch at a time, lost workers counted, a grid's membership test at its seed
bounds, each refusal's whole message, and the workers' tie to their parent.

Runs go to an executor that runs each one as it is submitted, here (`InProcess`), so every
line of cx4_suite/sweeps.py that a run takes runs in this process.
"""

import concurrent.futures
import json
import os
import sys

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import sweeps
import conftest  # pylint: disable=wrong-import-order

HOLD = {'time_limit': 0.1}  # s: a hold episode of 5 control steps
HOLD_GRID = {'time_limit': [0.1]}
HOLD_POLICY = f'{__name__}:hold_still'


def hold_still(time_step):
  """A `hold` policy: the home pose, fingers closed."""
  del time_step
  return conftest.HOME_ACTION


class InProcess(concurrent.futures.Executor):
  """An executor that runs each call as it is submitted, in this process."""

  def __init__(self):
    self.submitted = 0

  def submit(self, fn, *args, **kwargs):
    self.submitted += 1
    future = concurrent.futures.Future()
    try:
      future.set_result(fn(*args, **kwargs))
    except Exception as failure:  # pylint: disable=broad-except
      future.set_exception(failure)
    return future

  def map(self, fn, *iterables, timeout=None, chunksize=1):
    del timeout, chunksize
    return map(fn, *iterables)


class Outcomes(concurrent.futures.Executor):
  """A pool whose futures are done at once with what `outcome(i)` gives for the i-th run
  submitted (a record, or an exception to raise), without running anything."""

  def __init__(self, outcome):
    self.outcome = outcome
    self.submitted = []

  def submit(self, fn, *args, **kwargs):
    del fn, kwargs
    index = len(self.submitted)
    self.submitted.append(args)
    future = concurrent.futures.Future()
    result = self.outcome(index)
    if isinstance(result, BaseException):
      future.set_exception(result)
    else:
      future.set_result(result)
    return future


class Bar:
  """A progress bar that counts what it is told."""

  def __init__(self, total):
    self.total, self.updates, self.closed = total, 0, False

  def update(self, n):
    self.updates += n

  def close(self):
    self.closed = True


def _runs(count):
  return [sweeps.Run(params={'kp': float(i)}, seed=0) for i in range(count)]


# One run's record

def test_a_run_records_its_episode_field_by_field():
  record = sweeps.run_one('hold', HOLD, 3, hold_still)
  result = evaluation.run_episode(evaluation.load('hold', HOLD, 3), hold_still)
  assert set(record) == {'task', 'params', 'seed', 'policy', 'metrics', 'episode_return',
                         'wall_time', 'error'}
  assert (record['task'], record['params'], record['seed'], record['policy']) == (
      'hold', {'time_limit': 0.1}, 3, HOLD_POLICY)
  assert record['metrics'] == evaluation.json_ready(result.metrics)
  assert record['episode_return'] == result.episode_return != 0.0
  assert record['wall_time'] > 0.0 and record['error'] is None


def test_a_run_the_task_refuses_records_the_error_and_nothing_else():
  record = sweeps.run_one('hold', {'time_limit': -1.0}, 4, hold_still)
  assert record == {
      'task': 'hold', 'params': {'time_limit': -1.0}, 'seed': 4, 'policy': HOLD_POLICY,
      'metrics': {'success': False}, 'episode_return': 0.0, 'wall_time': 0.0,
      'error': record['error']}
  assert record['error'].startswith('InvalidParameterError: time_limit must be')


def test_a_record_stores_its_params_and_seed_in_their_json_form():
  record = sweeps._record('hold', {'kp': np.float32(0.5), 'v': (1, 2)}, np.int64(7), None,  # pylint: disable=protected-access
                          {'success': True}, 0.25, None, 1.5)
  assert record == {'task': 'hold', 'params': {'kp': 0.5, 'v': [1, 2]}, 'seed': 7,
                    'policy': None, 'metrics': {'success': True}, 'episode_return': 1.5,
                    'wall_time': 0.25, 'error': None}
  assert type(record['seed']) is int
  assert sweeps._record('hold', {}, 0, 'expert', {}, 0.0, 'x')['episode_return'] == 0.0  # pylint: disable=protected-access


def test_a_record_without_a_policy_is_a_scripted_runs():
  key = sweeps._record_key({'params': {'kp': 800}, 'seed': 2})  # pylint: disable=protected-access
  assert key == sweeps.run_key({'kp': 800.0}, 2.0, None)
  assert sweeps._record_key({'params': {}, 'seed': 2, 'policy': 'expert'}) == (  # pylint: disable=protected-access
      sweeps.run_key({}, 2, 'expert'))


# A sweep in this process

def test_a_sweep_gives_its_records_in_grid_order_seeds_innermost(tmp_path):
  grid = {'time_limit': [0.1, 0.06]}
  records = sweeps.sweep('hold', grid, episodes=2, seed=5, executor=InProcess(),
                         out=tmp_path / 'runs.jsonl', policy=hold_still)
  assert [(r['params']['time_limit'], r['seed']) for r in records] == [
      (0.1, 5), (0.1, 6), (0.06, 5), (0.06, 6)]
  assert {r['policy'] for r in records} == {HOLD_POLICY}
  again = sweeps.sweep('hold', grid, episodes=2, seed=5, executor=InProcess(),
                       out=tmp_path / 'runs.jsonl', resume=True, policy=hold_still)
  assert [{k: v for k, v in r.items() if k != 'wall_time'} for r in again] == [
      {k: v for k, v in r.items() if k != 'wall_time'} for r in records]


def test_a_resume_runs_only_the_runs_missing(tmp_path):
  out = tmp_path / 'runs.jsonl'
  sweeps.sweep('hold', {'time_limit': [0.1]}, episodes=1, executor=InProcess(), out=out,
               policy=hold_still)
  executor = InProcess()
  records = sweeps.sweep('hold', {'time_limit': [0.1]}, episodes=3, executor=executor,
                         out=out, resume=True, policy=hold_still)
  assert [r['seed'] for r in records] == [0, 1, 2]
  assert executor.submitted == 2  # runs only: the grid's checks go through map


def test_stream_yields_the_records_already_in_the_file_first(tmp_path):
  out = tmp_path / 'runs.jsonl'
  first = sweeps.sweep('hold', {'time_limit': [0.1]}, seed=1, executor=InProcess(), out=out,
                       policy=hold_still)
  streamed = list(sweeps.stream('hold', {'time_limit': [0.1]}, episodes=2, executor=InProcess(),
                                out=out, resume=True, policy=hold_still))
  assert streamed[0] == first[0]
  assert [r['seed'] for r in streamed] == [1, 0]


def test_resume_needs_an_out_file():
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps.stream('hold', {}, resume=True, policy=hold_still)
  assert str(refused.value) == 'resume=True needs an out file, got out=None'
  assert refused.value.parameter == 'resume' and refused.value.value is True


def test_plan_lists_one_run_of_seed_zero_by_default_with_its_policy():
  assert sweeps.plan('hold', {}, policy=hold_still) == [
      sweeps.Run(params={}, seed=0, policy=HOLD_POLICY)]
  assert sweeps.plan('hold', {'time_limit': [0.1, 0.2]}, episodes=2, seed=3,
                     policy=hold_still) == [
      sweeps.Run({'time_limit': 0.1}, 3, HOLD_POLICY), sweeps.Run({'time_limit': 0.1}, 4, HOLD_POLICY),
      sweeps.Run({'time_limit': 0.2}, 3, HOLD_POLICY), sweeps.Run({'time_limit': 0.2}, 4, HOLD_POLICY)]


def test_plan_checks_the_policy_against_the_task():
  with pytest.raises(errors.InvalidParameterError, match='policy'):
    sweeps.plan('hold', {})
  with pytest.raises(errors.InvalidParameterError, match='policy'):
    sweeps.plan('track', {}, policy=hold_still)


def test_plan_tries_the_grid_on_the_executor_it_is_given():
  executor = InProcess()
  executor.map = lambda fn, *iterables: [executor.submit(fn, *args).result()
                                         for args in zip(*iterables)]
  sweeps.plan('hold', {'time_limit': [0.1, 0.2, 0.3]}, policy=hold_still, executor=executor)
  assert executor.submitted == 3


def test_a_value_refused_alone_is_taken_in_a_combination_of_the_grid_that_loads():
  # A time limit too short for the default speed, long enough for a faster one.
  grid = {'time_limit': [3.0], 'v_max': [0.5], 'a_max': [5.0], 'dwell': [0.0],
          'grip_time': [0.1], 'settle_time': [0.0]}
  runs = sweeps.plan('pick_place', grid)
  assert len(runs) == 1
  with pytest.raises(errors.InvalidParameterError, match='time_limit'):
    sweeps.plan('pick_place', {'time_limit': [3.0], 'v_max': [0.07]})


# Run identity and membership

def test_run_keys_take_numbers_as_floats_keep_bools_and_sort_keys():
  assert sweeps.run_key({'kp': 800, 'v': [1, 2]}, 3) == sweeps.run_key({'v': [1.0, 2.0],
                                                                      'kp': 800.0}, 3.0)
  assert sweeps.run_key({'randomize': True}, 0) != sweeps.run_key({'randomize': 1}, 0)
  assert sweeps.run_key({}, 0, 'expert') != sweeps.run_key({}, 0)
  params, seed, policy = sweeps.run_key({'b': 1, 'a': None}, 2, 'm:p')
  assert json.loads(params) == {'a': None, 'b': 1.0} and params.index('"a"') < params.index('"b"')
  assert (seed, policy) == ('2.0', 'm:p')
  assert sweeps.run_key({'scene': [{'composer': 'set_joint_damping', 'damping': 2}]}, 0) == (
      sweeps.run_key({'scene': [{'composer': 'set_joint_damping', 'damping': 2.0,
                                 'joints': [f'joint_j{i}' for i in range(1, 7)]}]}, 0))


@pytest.mark.parametrize('seed_text, belongs', [
    ('2.0', False), ('3.0', True), ('5.0', True), ('6.0', False), ('4.5', False),
    ('"4"', False), ('4', False)])
def test_a_run_belongs_to_the_grid_by_its_params_seed_in_range_and_policy(seed_text, belongs):
  """A key's seed is the JSON text of a float (`run_key`): a whole one in the seeds' range."""
  test = sweeps._member_test({'kp': [800, 1600]}, range(3, 6), 'expert')  # pylint: disable=protected-access
  params, _, _ = sweeps.run_key({'kp': 800}, 0)
  assert test((params, seed_text, 'expert')) is belongs


def test_a_run_of_other_params_or_policy_does_not_belong():
  test = sweeps._member_test({'kp': [800, 1600]}, range(3, 6), 'expert')  # pylint: disable=protected-access
  assert test(sweeps.run_key({'kp': 1600}, 4, 'expert'))
  assert not test(sweeps.run_key({'kp': 400}, 4, 'expert'))
  assert not test(sweeps.run_key({'kp': 800}, 4, None))
  assert not test(sweeps.run_key({'kp': 800}, 4, 'm:p'))


# Runs handed to the pool a batch at a time

def test_runs_go_to_the_pool_in_flight_at_most_and_in_their_order():
  assert sweeps.IN_FLIGHT == 256
  count = sweeps.IN_FLIGHT + 44
  pool = Outcomes(lambda i: {'run': i})
  records = sweeps._run_all(pool, 'track', iter(_runs(count)), count, None, None)  # pylint: disable=protected-access
  assert next(records) == {'run': 0}
  assert len(pool.submitted) == sweeps.IN_FLIGHT
  assert [r['run'] for r in records] == list(range(1, count))
  assert len(pool.submitted) == count
  assert [args[1] for args in pool.submitted] == [{'kp': float(i)} for i in range(count)]
  assert pool.submitted[0] == ('track', {'kp': 0.0}, 0, None)


def test_progress_counts_each_finished_run_and_closes():
  bars = []
  progress = lambda total: bars.append(Bar(total)) or bars[-1]  # pylint: disable=unnecessary-lambda-assignment
  list(sweeps._run_all(Outcomes(lambda i: {}), 'track', iter(_runs(5)), 5, None, progress))  # pylint: disable=protected-access
  assert (bars[0].total, bars[0].updates, bars[0].closed) == (5, 5, True)


def test_runs_that_lost_their_worker_are_counted_after_the_others_finish():
  bars = []
  progress = lambda total: bars.append(Bar(total)) or bars[-1]  # pylint: disable=unnecessary-lambda-assignment
  lost = lambda i: concurrent.futures.process.BrokenProcessPool('gone') if i in (1, 3) else {'run': i}  # pylint: disable=unnecessary-lambda-assignment
  records = []
  with pytest.raises(errors.SweepInterruptedError) as interrupted:
    for record in sweeps._run_all(Outcomes(lost), 'track', iter(_runs(6)), 6, None, progress):  # pylint: disable=protected-access
      records.append(record)
  assert [r['run'] for r in records] == [0, 2, 4, 5]
  assert str(interrupted.value) == (
      '2 of 6 runs lost their worker (BrokenProcessPool: gone); the finished runs are saved:'
      ' resume the sweep to run the others')
  assert (bars[0].updates, bars[0].closed) == (4, True)


def test_a_worker_lost_without_a_reason_says_so():
  lost = lambda i: concurrent.futures.CancelledError()  # pylint: disable=unnecessary-lambda-assignment
  with pytest.raises(errors.SweepInterruptedError, match=r'^1 of 1 runs lost their worker'
                     r' \(CancelledError: no reason given\)'):
    list(sweeps._run_all(Outcomes(lost), 'track', iter(_runs(1)), 1, None, None))  # pylint: disable=protected-access


def test_a_pool_broken_at_submit_stops_handing_out_runs():
  class Broken(Outcomes):
    def submit(self, fn, *args, **kwargs):
      if len(self.submitted) == 2:
        raise concurrent.futures.process.BrokenProcessPool('pool broken')
      return super().submit(fn, *args, **kwargs)

  pool = Broken(lambda i: {'run': i})
  with pytest.raises(errors.SweepInterruptedError, match=r'^3 of 5 runs lost their worker'
                     r' \(BrokenProcessPool: pool broken\)'):
    list(sweeps._run_all(pool, 'track', iter(_runs(5)), 5, None, None))  # pylint: disable=protected-access
  assert len(pool.submitted) == 2


def test_a_run_that_raises_stops_the_sweep_and_cancels_the_runs_not_started():
  futures = []

  class Pending(concurrent.futures.Executor):
    def submit(self, fn, *args, **kwargs):
      future = concurrent.futures.Future()
      if not futures:
        future.set_exception(ValueError('a bug'))
      futures.append(future)
      return future

  bars = []
  progress = lambda total: bars.append(Bar(total)) or bars[-1]  # pylint: disable=unnecessary-lambda-assignment
  with pytest.raises(ValueError, match='a bug'):
    list(sweeps._run_all(Pending(), 'track', iter(_runs(4)), 4, None, progress))  # pylint: disable=protected-access
  assert [f.cancelled() for f in futures] == [False, True, True, True]
  assert bars[0].closed


def test_the_errors_of_a_lost_worker(monkeypatch):
  distributed = pytest.importorskip('distributed')
  lost = sweeps._worker_lost_errors()  # pylint: disable=protected-access
  assert lost == (concurrent.futures.BrokenExecutor, concurrent.futures.CancelledError,
                  distributed.KilledWorker)
  monkeypatch.delitem(sys.modules, 'distributed')
  assert sweeps._worker_lost_errors() == lost[:2]  # pylint: disable=protected-access


# Runs handed to a Dask executor several to a task

def _dask_outcomes(outcome):
  """A Dask client's executor (for `sweeps`) whose tasks are done at once, in this process:
  a task's runs by `outcome(i)` for the i-th run submitted (a record, or an exception)."""
  distributed = pytest.importorskip('distributed')

  class DaskOutcomes(distributed.cfexecutor.ClientExecutor):
    """Runs `run_one` and `run_runs` as submitted, each run's outcome made up."""

    def __init__(self):
      super().__init__(client=None)
      self.tasks, self.resent = [], []

    def submit(self, fn, *args, **kwargs):
      del kwargs
      task, pairs = (args[0], [args[1:3]]) if fn is sweeps.run_one else args[:2]
      self.tasks.append([params['kp'] for params, _ in pairs])
      future = concurrent.futures.Future()
      try:
        future.set_result(fn(*args))
      except Exception as failure:  # pylint: disable=broad-except
        future.set_exception(failure)
      del task
      return future

  def made_up(task, params, seed, policy=None):
    del task, seed, policy
    result = outcome(int(params['kp']))
    if isinstance(result, BaseException):
      raise result
    return result

  return DaskOutcomes(), made_up


def test_a_dask_executor_gets_tasks_of_four_runs_then_fewer_down_to_one(monkeypatch):
  """64 runs: tasks of up to 4 runs while 32 or more are unsent, down to 1 below 16."""
  pool, made_up = _dask_outcomes(lambda i: {'run': i})
  monkeypatch.setattr(sweeps, 'run_one', made_up)
  records = list(sweeps._run_all(pool, 'track', iter(_runs(64)), 64, None, None))  # pylint: disable=protected-access
  assert [record['run'] for record in records] == list(range(64))
  assert [len(task) for task in pool.tasks] == [4] * 9 + [3] * 2 + [2] * 4 + [1] * 14
  assert [kp for task in pool.tasks for kp in task] == [float(i) for i in range(64)]


def test_any_other_executor_gets_one_run_a_task():
  pool = Outcomes(lambda i: {'run': i})
  list(sweeps._run_all(pool, 'track', iter(_runs(64)), 64, None, None))  # pylint: disable=protected-access
  assert len(pool.submitted) == 64


@pytest.mark.parametrize('unsent, size', [
    (10**6, 4), (33, 4), (32, 4), (31, 3), (24, 3), (23, 2), (16, 2), (15, 1), (1, 1), (0, 1)])
def test_a_dask_task_carries_an_eighth_of_the_unsent_runs_at_most_four(unsent, size):
  pool, _ = _dask_outcomes(lambda i: {})
  assert sweeps._task_size(pool, unsent) == size  # pylint: disable=protected-access
  assert sweeps._task_size(Outcomes(lambda i: {}), unsent) == 1  # pylint: disable=protected-access


def test_a_dask_executor_is_known_only_with_distributed_loaded(monkeypatch):
  pool, _ = _dask_outcomes(lambda i: {})
  assert sweeps._is_dask(pool)  # pylint: disable=protected-access
  assert not sweeps._is_dask(InProcess())  # pylint: disable=protected-access
  monkeypatch.delitem(sys.modules, 'distributed')
  assert not sweeps._is_dask(pool)  # pylint: disable=protected-access


def test_a_run_that_raises_within_a_task_keeps_the_runs_before_it_and_raises_alone(monkeypatch):
  """Run 2 of the task of runs 0-3 raises: runs 0 and 1 are yielded, then runs 2 and 3 go
  out again (in tasks of one: 2 runs are unsent), and run 2's error propagates."""
  pool, made_up = _dask_outcomes(lambda i: ValueError('a bug') if i == 2 else {'run': i})
  monkeypatch.setattr(sweeps, 'run_one', made_up)
  bars = []
  progress = lambda total: bars.append(Bar(total)) or bars[-1]  # pylint: disable=unnecessary-lambda-assignment
  records = []
  with pytest.raises(ValueError, match='a bug'):
    for record in sweeps._run_all(pool, 'track', iter(_runs(40)), 40, None, progress):  # pylint: disable=protected-access
      records.append(record)
  assert [record['run'] for record in records] == [0, 1] + list(range(4, 40))
  assert pool.tasks[0] == [0.0, 1.0, 2.0, 3.0]
  assert pool.tasks[-2:] == [[2.0], [3.0]]
  assert (bars[0].updates, bars[0].closed) == (len(records), True)


def test_run_runs_returns_the_records_before_a_run_that_raises_and_raises_for_the_first(
    monkeypatch):
  monkeypatch.setattr(sweeps, 'run_one', lambda task, params, seed, policy=None: (
      (_ for _ in ()).throw(ValueError('a bug')) if seed == 7 else {'seed': seed}))
  assert sweeps.run_runs('track', [({}, 5), ({}, 6)]) == [{'seed': 5}, {'seed': 6}]
  assert sweeps.run_runs('track', [({}, 5), ({}, 7), ({}, 8)]) == [{'seed': 5}]
  with pytest.raises(ValueError, match='a bug'):
    sweeps.run_runs('track', [({}, 7), ({}, 8)])


def test_each_run_of_a_dask_task_gets_the_sweeps_task_and_policy(monkeypatch):
  pool, _ = _dask_outcomes(lambda i: {})
  monkeypatch.setattr(sweeps, 'run_one', lambda task, params, seed, policy=None: {
      'run': int(params['kp']), 'task': task, 'policy': policy})
  records = list(sweeps._run_all(pool, 'track', iter(_runs(64)), 64, 'a policy', None))  # pylint: disable=protected-access
  assert len(pool.tasks[0]) == 4
  assert {(record['task'], record['policy']) for record in records} == {('track', 'a policy')}


def test_dask_tasks_keep_at_most_in_flight_runs_pending(monkeypatch):
  pool, made_up = _dask_outcomes(lambda i: {'run': i})
  monkeypatch.setattr(sweeps, 'run_one', made_up)
  monkeypatch.setattr(sweeps, 'IN_FLIGHT', 6)
  yielded = 0
  for _ in sweeps._run_all(pool, 'track', iter(_runs(64)), 64, None, None):  # pylint: disable=protected-access
    assert sum(len(task) for task in pool.tasks) - yielded <= 6
    yielded += 1
  assert [len(task) for task in pool.tasks[:2]] == [4, 2]  # the second cut to the limit


def test_a_run_that_raised_once_within_a_task_runs_again_and_the_sweep_goes_on(monkeypatch):
  """Run 2 raises the first time only (a passing fault): sent again, it and every run after
  it, those not yet handed out included, finish."""
  raised = []

  def outcome(i):
    if i == 2 and not raised:
      raised.append(i)
      return OSError('a passing fault')
    return {'run': i}

  pool, made_up = _dask_outcomes(outcome)
  monkeypatch.setattr(sweeps, 'run_one', made_up)
  monkeypatch.setattr(sweeps, 'IN_FLIGHT', 8)  # runs 8 and after are not out when 2 raises
  records = list(sweeps._run_all(pool, 'track', iter(_runs(40)), 40, None, None))  # pylint: disable=protected-access
  assert sorted(record['run'] for record in records) == list(range(40))
  assert raised == [2]


def test_the_runs_of_a_dask_task_that_lost_its_worker_are_counted_lost(monkeypatch):
  """Task 0 (runs 0-3) loses its worker: 4 of the 40 runs are lost, the others finish."""
  pool, made_up = _dask_outcomes(
      lambda i: concurrent.futures.CancelledError('gone') if i == 0 else {'run': i})
  monkeypatch.setattr(sweeps, 'run_one', made_up)
  records = []
  with pytest.raises(errors.SweepInterruptedError, match=r'^4 of 40 runs lost their worker'
                     r' \(CancelledError: gone\)'):
    for record in sweeps._run_all(pool, 'track', iter(_runs(40)), 40, None, None):  # pylint: disable=protected-access
      records.append(record)
  assert [record['run'] for record in records] == list(range(4, 40))


# What is refused before any run, by name

@pytest.mark.parametrize('kwargs, text', [
    ({'executor': object()}, 'executor must be a concurrent.futures.Executor (local_executor(),'
                             " a Dask client's get_executor()) or None for a local process pool,"
                             ' got <object object at'),
    ({'policy': 3}, "policy must be a callable policy(time_step) -> action, 'expert' or None,"
                    ' got 3'),
    ({'progress': 3}, 'progress must be a callable progress(total=n), such as tqdm.tqdm, or'
                      ' None, got 3'),
    ({'out': 3}, 'out must be the path of a results file or None, got 3'),
])
def test_the_arguments_no_task_checks_are_refused_by_name(kwargs, text):
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps.stream('hold', {}, **kwargs)
  assert str(refused.value).startswith(text)


def test_an_executor_needs_both_submit_and_map():
  class SubmitOnly:
    def submit(self):
      pass

  with pytest.raises(errors.InvalidParameterError, match='^executor must be'):
    sweeps.stream('hold', {}, executor=SubmitOnly())
  sweeps.stream('hold', {}, executor=InProcess(), policy='expert', progress=Bar, out=None)


@pytest.mark.parametrize('grid, error, text', [
    ([], errors.InvalidParameterError, 'grid must be a dict of parameter name -> list of values,'
                                       ' got []'),
    ({'random': [1]}, errors.InvalidParameterError, "'random' cannot be a grid key: seeds come"
                                                    " from seed and episodes; tunable parameters"
                                                    " of 'hold': kp, action, time_limit, scene"),
    ({'speed': [1]}, errors.UnknownParameterError, "task 'hold' has no parameter 'speed';"
                                                   ' tunable parameters: kp, action, time_limit,'
                                                   ' scene'),
    ({'kp': []}, errors.InvalidParameterError, "grid['kp'] must be a non-empty list of values,"
                                               ' got []'),
    ({'kp': (1,)}, errors.InvalidParameterError, "grid['kp'] must be a non-empty list of values,"
                                                 ' got (1,)'),
    ({'kp': [800, 800.0]}, errors.InvalidParameterError, "grid['kp'] lists 800.0 more than once"),
    ({'kp': [{1}]}, errors.InvalidParameterError, "grid['kp'] value {1} must be a finite number,"
                                                  ' string, bool, None, composer (an object with'
                                                  ' to_dict()), or a list, tuple or dict of them'),
])
def test_a_grid_is_refused_naming_its_key(grid, error, text):
  with pytest.raises(error) as refused:
    sweeps.plan('hold', grid, policy=hold_still)
  assert str(refused.value) == text


def test_a_policy_or_task_that_cannot_reach_the_workers_is_named(monkeypatch):
  unpicklable = lambda time_step: conftest.HOME_ACTION  # pylint: disable=unnecessary-lambda-assignment
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps._check_picklable(unpicklable)  # pylint: disable=protected-access
  assert str(refused.value).startswith(f'policy {unpicklable!r} cannot be sent to the sweep\'s'
                                       ' worker processes (')
  assert str(refused.value).endswith("pass a function defined at a module's top level, or"
                                     " 'expert'")
  sweeps._check_picklable(hold_still)  # pylint: disable=protected-access
  monkeypatch.setattr(sweeps.suite, 'SUITE', sweeps.suite._built_in_tasks())  # pylint: disable=protected-access

  def mine(random=None, environment_kwargs=None):
    """A task factory of this test's own, which no other process can import."""
    return sweeps.suite.load('cx4', 'hold', {'random': random},
                             environment_kwargs=environment_kwargs)

  task = sweeps.suite.Registration('mine', mine, ())
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps._check_sendable(task)  # pylint: disable=protected-access
  assert str(refused.value).startswith("task 'mine' cannot be sent to the sweep's worker"
                                       ' processes (')
  assert str(refused.value).endswith("register a factory defined at a module's top level, or"
                                     " name the task 'module:factory'")
  sweeps._check_sendable('hold')  # pylint: disable=protected-access


# The local pool and its workers' tie to their parent

def test_the_local_pool_spawns_workers_tied_to_this_process():
  with sweeps.local_executor(workers=3) as pool:
    assert pool._max_workers == 3  # pylint: disable=protected-access
    assert pool._mp_context.get_start_method() == 'spawn'  # pylint: disable=protected-access
    assert pool._initializer is sweeps._exit_with_parent  # pylint: disable=protected-access
    assert pool._initargs == (os.getpid(),)  # pylint: disable=protected-access
  with sweeps.local_executor() as pool:
    assert pool._max_workers == os.cpu_count()  # pylint: disable=protected-access
  with sweeps.local_executor(workers=np.int64(1)) as pool:
    assert pool._max_workers == 1  # pylint: disable=protected-access
  for workers in (0, 1.0, True):
    with pytest.raises(errors.InvalidParameterError) as refused:
      sweeps.local_executor(workers=workers)
    assert str(refused.value) == f'workers must be an integer >= 1, got {workers!r}'


def test_a_worker_asks_the_kernel_to_end_it_with_its_parent_and_watches_too(monkeypatch):
  calls, threads = [], []

  class Libc:
    def prctl(self, option, value):
      calls.append((option, value.value))

  class Thread:
    def __init__(self, target, args, name, daemon):
      threads.append((target, args, name, daemon))

    def start(self):
      threads.append('started')

  monkeypatch.setattr(sweeps.ctypes, 'CDLL', lambda name: Libc())
  monkeypatch.setattr(sweeps.threading, 'Thread', Thread)
  monkeypatch.setattr(sweeps.sys, 'platform', 'linux')
  sweeps._exit_with_parent(1234)  # pylint: disable=protected-access
  assert sweeps.PR_SET_PDEATHSIG == 1
  assert calls == [(1, sweeps.signal.SIGKILL)]
  assert threads == [(sweeps._watch_parent, (1234,), 'parent-watch', True), 'started']  # pylint: disable=protected-access
  calls.clear()
  threads.clear()
  monkeypatch.setattr(sweeps.sys, 'platform', 'darwin')
  sweeps._exit_with_parent(1234)  # pylint: disable=protected-access
  assert not calls and threads[-1] == 'started'


def test_a_worker_whose_parent_died_exits_with_status_one(monkeypatch):
  class Exited(Exception):
    pass

  def exit_(status):
    raise Exited(status)

  parents = iter([7, 7, 1])
  sleeps = []
  monkeypatch.setattr(sweeps.os, '_exit', exit_)
  monkeypatch.setattr(sweeps.os, 'getppid', lambda: next(parents))
  monkeypatch.setattr(sweeps.time, 'sleep', sleeps.append)
  with pytest.raises(Exited) as exited:
    sweeps._watch_parent(7)  # pylint: disable=protected-access
  assert exited.value.args == (1,) and sweeps.ORPHAN_EXIT_STATUS == 1
  assert sleeps == [1.0, 1.0] and sweeps.PARENT_POLL_INTERVAL == 1.0


def wrong_shape(time_step):
  """A `hold` policy whose actions have the wrong shape."""
  del time_step
  return np.zeros(3)


class Tracked(concurrent.futures.Future):
  """A future that counts when its result is taken."""

  def __init__(self, pool):
    super().__init__()
    self.pool = pool

  def result(self, timeout=None):
    self.pool.taken += 1
    return super().result(timeout)


class SlowFirst(concurrent.futures.Executor):
  """A pool whose first run finishes only once `release_at` runs are submitted, the others at
  once; it keeps the most runs ever handed to it and not yet taken back."""

  def __init__(self, release_at):
    self.release_at = release_at
    self.futures, self.taken, self.most_in_flight = [], 0, 0

  def submit(self, fn, *args, **kwargs):
    del fn, kwargs
    future = Tracked(self)
    if self.futures:
      future.set_result({'run': len(self.futures)})
    self.futures.append(future)
    if len(self.futures) == self.release_at:
      self.futures[0].set_result({'run': 0})
    self.most_in_flight = max(self.most_in_flight, len(self.futures) - self.taken)
    return future


def test_never_more_than_in_flight_runs_are_out_at_once():
  count = 3 * sweeps.IN_FLIGHT
  pool = SlowFirst(release_at=2 * sweeps.IN_FLIGHT)
  records = list(sweeps._run_all(pool, 'track', iter(_runs(count)), count, None, None))  # pylint: disable=protected-access
  assert sorted(r['run'] for r in records) == list(range(count))
  assert pool.most_in_flight == sweeps.IN_FLIGHT


def test_stream_runs_one_episode_of_seed_zero_by_default_and_tells_progress(tmp_path):
  bars = []
  progress = lambda total: bars.append(Bar(total)) or bars[-1]  # pylint: disable=unnecessary-lambda-assignment
  out = tmp_path / 'runs.jsonl'
  records = list(sweeps.stream('hold', HOLD_GRID, executor=InProcess(), out=out,
                               policy=hold_still, progress=progress))
  assert [(r['params'], r['seed']) for r in records] == [({'time_limit': 0.1}, 0)]
  assert (bars[0].total, bars[0].updates) == (1, 1)
  records = list(sweeps.stream('hold', {'time_limit': [0.1, 0.06]}, episodes=2, executor=InProcess(),
                               out=out, resume=True, policy=hold_still, progress=progress))
  assert len(records) == 4
  assert (bars[1].total, bars[1].updates) == (3, 3)  # one of the four was in the file


def test_a_resume_yields_only_the_runs_of_its_own_policy(tmp_path):
  out = tmp_path / 'runs.jsonl'
  sweeps.sweep('hold', HOLD_GRID, executor=InProcess(), out=out, policy=hold_still)
  streamed = list(sweeps.stream('hold', HOLD_GRID, executor=InProcess(), out=out, resume=True,
                                policy=wrong_shape))
  assert [r['policy'] for r in streamed] == [f'{__name__}:wrong_shape']


def test_stream_checks_resume_and_out_when_called(tmp_path):
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps.stream('hold', HOLD_GRID, resume='yes', policy=hold_still)
  assert str(refused.value) == "resume must be True or False, got 'yes'"
  missing = tmp_path / 'no folder' / 'runs.jsonl'
  with pytest.raises(errors.InvalidParameterError) as refused:
    sweeps.stream('hold', HOLD_GRID, out=missing, policy=hold_still)
  assert refused.value.parameter == 'out' and str(missing.parent) in str(refused.value)


def test_stream_tries_the_grid_on_its_executor():
  executor = InProcess()
  mapped = []
  executor.map = lambda fn, *iterables: mapped.append(fn) or list(map(fn, *iterables))
  list(sweeps.stream('hold', {'time_limit': [0.1, 0.06]}, executor=executor,
                     policy=hold_still))
  assert mapped == [sweeps._check_setting]  # pylint: disable=protected-access


def test_a_task_of_this_process_that_cannot_travel_is_refused_with_a_local_pool(monkeypatch):
  monkeypatch.setattr(sweeps.suite, 'SUITE', sweeps.suite._built_in_tasks())  # pylint: disable=protected-access

  def local(random=None, environment_kwargs=None):
    """A task only this process has."""
    return sweeps.suite.load('cx4', 'hold', {'random': random},
                             environment_kwargs=environment_kwargs)

  sweeps.suite.register_task('local', local)
  with sweeps.local_executor(1) as pool, pytest.raises(
      errors.InvalidParameterError, match="^task 'local' cannot be sent to the sweep's worker"):
    list(sweeps.stream('local', {}, executor=pool, policy=hold_still))


def test_a_run_is_seeded_and_keeps_its_episodes_error():
  kwargs = {'time_limit': 0.1}
  for seed in (3, 4):
    record = sweeps.run_one('reach', kwargs, seed, hold_still_reach)
    result, = evaluation.evaluate('reach', kwargs, seed=seed, policy=hold_still_reach)
    assert record['metrics'] == evaluation.json_ready(result.metrics)
  assert (sweeps.run_one('reach', kwargs, 3, hold_still_reach)['metrics']
          != sweeps.run_one('reach', kwargs, 4, hold_still_reach)['metrics'])
  record = sweeps.run_one('hold', HOLD, 0, wrong_shape)
  assert record['error'].startswith('InvalidActionError: action must have shape (7,)')
  assert record['metrics'] == {'success': False}


def test_a_value_refused_alone_is_tried_with_every_combination_of_the_others():
  grid = {'time_limit': [3.0], 'v_max': [0.07, 0.5], 'a_max': [5.0], 'dwell': [0.0],
          'grip_time': [0.1], 'settle_time': [0.0]}
  assert len(sweeps.plan('pick_place', grid)) == 2  # 3 s suits v_max 0.5, the second


def test_a_run_key_refuses_what_is_not_finite():
  for value in (float('nan'), float('inf')):
    with pytest.raises(ValueError):
      sweeps.run_key({'kp': value}, 0)


def hold_still_reach(time_step):
  """A `reach` policy that holds the arm where it starts (joint mode)."""
  del time_step
  return conftest.HOME_ACTION
