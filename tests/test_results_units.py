"""The JSON Lines store at its edges: each refusal's whole message and the parameter it
names, the JSON form of every kind of value, files read in many chunks, a named pipe read
without waiting for a writer, and a record that holds NaN."""

import errno
import math
import os
import threading

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import results


class Gain:
  """A stand-in for a composer: a value with to_dict(), whose dict holds what it was given."""

  def __init__(self, kp):
    self.kp = kp

  def to_dict(self):
    return {'composer': 'set_arm_kp', 'kp': self.kp}


def _record(seed, **more):
  return {'task': 'track', 'params': {'kp': 800.0}, 'seed': seed,
          'metrics': {'success': True}, **more}


def _refusal(error, call, *args, **kwargs):
  with pytest.raises(error) as refused:
    call(*args, **kwargs)
  return refused.value


# What is refused, by name

def test_read_records_names_its_path_parameter():
  error = _refusal(errors.InvalidParameterError, results.read_records, 3)
  assert str(error) == 'path must be a path (str, bytes or os.PathLike), got 3'
  assert error.parameter == 'path'


def test_read_records_of_a_missing_file_says_so(tmp_path):
  missing = tmp_path / 'none.jsonl'
  assert str(_refusal(errors.InvalidParameterError, results.read_records, missing)) == (
      f'{missing}: cannot read results there (No such file or directory): expected a results'
      ' file')


def test_read_records_of_a_named_pipe_refuses_it_without_waiting_for_a_writer(tmp_path):
  pipe = tmp_path / 'runs.jsonl'
  os.mkfifo(pipe)
  outcome = []
  reader = threading.Thread(target=lambda: outcome.append(
      _refusal(errors.InvalidParameterError, results.read_records, pipe)), daemon=True)
  reader.start()
  reader.join(timeout=10.0)
  if reader.is_alive():  # blocked in open(): release it with a writer, then fail
    with open(pipe, 'wb'):
      pass
    reader.join()
    pytest.fail('read_records waited for a writer of the named pipe')
  assert str(outcome[0]) == (f'{pipe} is a named pipe, not a regular file: results are kept'
                             ' in a regular file (or a link to one)')


def test_a_writer_names_a_bad_task_name_and_resume(tmp_path):
  error = _refusal(errors.InvalidParameterError, results.Writer, tmp_path / 'a.jsonl', 3)
  assert str(error) == 'task_name must be the name of a task (str), got 3'
  assert (error.parameter, error.requirement, error.value) == (
      'task_name', 'must be the name of a task (str)', 3)
  error = _refusal(errors.InvalidParameterError, results.Writer, tmp_path / 'a.jsonl',
                   'track', resume='yes')
  assert str(error) == "resume must be True or False, got 'yes'"
  assert error.parameter == 'resume'


def test_a_writer_of_a_file_that_holds_results_asks_for_resume(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    writer.write(_record(0))
  error = _refusal(errors.InvalidParameterError, results.Writer(path, 'track').__enter__)
  assert str(error) == (f'{path} already holds results: resume that sweep (resume=True,'
                        ' --resume) or choose a new file')


def test_a_second_writer_is_told_the_file_is_in_use(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track'):
    error = _refusal(errors.InvalidParameterError, results.Writer(path, 'track').__enter__)
  assert str(error) == (f'{path} is in use by another sweep: wait for it to end, or choose'
                        ' another file')


def test_a_writer_appends_only_run_records_of_its_task_and_names_the_keys(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    error = _refusal(errors.InvalidParameterError, writer.write, {'task': 'track'})
    assert str(error) == (f"{path}: can only append run records of task 'track' (dicts with"
                          " keys task, params, seed, metrics), got {'task': 'track'}")
    with pytest.raises(errors.InvalidParameterError, match="of task 'track'"):
      writer.write(_record(0) | {'task': 'move'})
    writer.write(_record(0))
  assert results.read_records(path) == [_record(0)]


def test_a_record_holding_nan_is_refused_and_the_file_keeps_what_it_had(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    writer.write(_record(0))
    with pytest.raises(ValueError):
      writer.write(_record(1, metrics={'final_error': math.nan}))
  assert results.read_records(path) == [_record(0)]


def test_a_failed_read_names_the_cause_and_gives_no_advice_it_lacks(tmp_path, monkeypatch):
  path = tmp_path / 'runs.jsonl'
  path.write_bytes(b'')

  def failing(*args):
    del args
    raise OSError(errno.EIO, os.strerror(errno.EIO))

  monkeypatch.setattr(os, 'pread', failing)
  error = _refusal(errors.ResultsFileError, results.read_records, path)
  assert str(error) == f'{path}: cannot read it (Input/output error)'
  assert error.errno == errno.EIO


def test_a_failed_write_names_the_records_kept(tmp_path, monkeypatch):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    writer.write(_record(0))

    def failing(*args):
      del args
      raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, 'write', failing)
    error = _refusal(errors.ResultsFileError, writer.write, _record(1))
    monkeypatch.undo()
  assert str(error) == (f'{path}: a result could not be saved (No space left on device); the'
                        ' file keeps the 1 complete record before it: fix the cause, then'
                        ' resume')


# Reading

def test_a_file_read_in_many_chunks_gives_every_record_once(tmp_path, monkeypatch):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    for seed in range(5):
      writer.write(_record(seed))
  monkeypatch.setattr(results, 'READ_SIZE', 7)  # bytes: many reads a record
  assert results.read_records(path) == [_record(seed) for seed in range(5)]
  with results.Writer(path, 'track', resume=True) as writer:
    assert writer.records == [_record(seed) for seed in range(5)]


def test_the_stated_sizes():
  assert results.READ_SIZE == 1 << 20  # bytes a read
  assert results.EXCERPT_LENGTH == 80  # bytes of a refused line quoted
  assert results.RECORD_KEYS == ('task', 'params', 'seed', 'metrics')
  assert results.RECORD_START == b'{"task": '


def test_a_refused_line_is_quoted_to_eighty_bytes(tmp_path):
  path = tmp_path / 'runs.jsonl'
  path.write_bytes(b'x' * 100 + b'\n')
  error = _refusal(errors.InvalidParameterError, results.read_records, path)
  assert str(error) == (f'{path}, line 1: not a sweep run record: expected a JSON object with'
                        f" keys task, params, seed, metrics, got {b'x' * 80!r}")


# The JSON form

@pytest.mark.parametrize('value, form', [
    (None, None), ('kp', 'kp'), (True, True), (np.bool_(False), False),
    (3, 3), (np.int64(3), 3), (np.uint8(3), 3), (0.5, 0.5), (np.float32(0.5), 0.5),
    ((1, 2.5), [1, 2.5]), ([np.int32(1), (True, None)], [1, [True, None]]),
    ({'a': (1, 2), 'b': {'c': np.float64(0.25)}}, {'a': [1, 2], 'b': {'c': 0.25}}),
    (Gain((800, np.float32(0.5))), {'composer': 'set_arm_kp', 'kp': [800, 0.5]}),
    ([Gain(1600)], [{'composer': 'set_arm_kp', 'kp': 1600}]),
])
def test_json_form(value, form):
  converted = results.json_form(value)
  assert converted == form
  assert type(converted) is type(form)


def test_json_form_keeps_the_types_it_makes():
  assert type(results.json_form(np.int64(3))) is int
  assert type(results.json_form(np.float32(0.5))) is float
  assert type(results.json_form(np.bool_(True))) is bool
  assert [type(item) for item in results.json_form((np.int8(1), np.float64(2.0)))] == [int,
                                                                                     float]


@pytest.mark.parametrize('value, text', [
    ({'a'}, "set {'a'} has no JSON form"),
    ({1: 'a'}, "dict {1: 'a'} has no JSON form"),
    (1j, 'complex 1j has no JSON form'),
    (b'x', "bytes b'x' has no JSON form"),
])
def test_json_form_refuses_what_a_record_cannot_store(value, text):
  with pytest.raises(TypeError) as refused:
    results.json_form(value)
  assert str(refused.value) == text
