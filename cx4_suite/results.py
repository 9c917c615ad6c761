"""JSON Lines results files: one run record per line, read, or appended under a lock.

    from cx4_suite import results
    records = results.read_records('runs.jsonl')
    with results.Writer('runs.jsonl', 'track', resume=True) as writer:
      writer.records  # the runs already in the file
      writer.write(record)

A run record is a JSON object holding at least `RECORD_KEYS`. The writer
appends each record, 'task' first, as one whole line with a single `os.write`,
then fsyncs it, so a killed writer leaves at worst a torn last line: the
beginning of a record (`RECORD_START`...), cut short. Readers ignore a torn
last line; a complete last record that lacks only its newline is a record.
A write or fsync that fails (a full disk, an I/O error) cuts the file back to
the records before it and raises `errors.ResultsFileError`. Results live in
regular files: a device, pipe or folder is refused before anything is read
from it or written to it (the writer by the output-file policy, `outputs`). A
symbolic link is followed, and a missing target of one in an existing folder is
created.
"""

import fcntl
import json
import numbers
import os
import stat

import numpy as np

from cx4_suite import errors
from cx4_suite import outputs
from cx4_suite import validation

NEWLINE = b'\n'
RECORD_KEYS = ('task', 'params', 'seed', 'metrics')  # every run record has these
RECORD_START = b'{"task": '  # how every written record begins
EXCERPT_LENGTH = 80  # bytes of a refused line quoted in its error
READ_SIZE = 1 << 20  # bytes per read of an existing file


def read_records(path):
  """Returns the records of a results file, in file order, ignoring a torn last line.

  Raises:
    InvalidParameterError: for a line that is not a run record (other than a torn last
      one), or a path that is not a regular file that can be opened.
    ResultsFileError: if reading the file fails.
  """
  path = os.fsdecode(os.fspath(validation.path('path', path)))
  try:
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
  except OSError as failure:
    raise errors.InvalidParameterError(
        f'{path}: cannot read results there ({failure.strerror}): expected a results'
        ' file') from None
  try:
    _check_regular(descriptor, path)
    records, _ = _parse(path, _read_all(descriptor, path))
  finally:
    os.close(descriptor)
  return records


class Writer:
  """Appends run records of one task to a results file, holding an exclusive lock on it.

  Use it as a context manager for the whole job. Entering opens the file
  (creating it if missing), locks it, and checks what it holds before changing
  anything: without `resume` it must be empty; with `resume` every line must be
  a run record of `task_name`, except that a torn last line is dropped at the
  first write. A complete last record that lacks its newline is kept, the
  newline written before the next record. A file the writer created is removed
  on exit if no record was written to it. A symbolic link is followed.

  Attributes:
    path: the results file.
    task_name: the task of every record in the file.
    resume: whether records already in the file are kept.
    records: the valid records already in the file, in file order (set on enter).
  """

  def __init__(self, path, task_name, resume=False):
    self.path = outputs.check(path, 'out', append=True)
    if not isinstance(task_name, str):
      raise validation.invalid('task_name', 'must be the name of a task (str)', task_name)
    self.task_name = task_name
    self.resume = validation.boolean('resume', resume)
    self.records = []
    self._descriptor = None
    self._created = False
    self._written = 0
    self._target = os.path.realpath(self.path)  # what a symbolic link names
    self._size = 0  # bytes in the file once the repairs due are made
    self._keep = None  # bytes kept of the file at the next write, None for all
    self._prefix = b''  # written before the first record: a newline the file lacks

  def __enter__(self):
    self._descriptor, self._created = outputs.open_output(
        self.path, 'out', append=True, flags=os.O_RDWR | os.O_APPEND)
    try:
      _lock(self._descriptor, self.path)
      self._check(_read_all(self._descriptor, self.path))
    except BaseException:
      os.close(self._descriptor)
      raise
    return self

  def __exit__(self, *exception):
    try:
      if self._created and not self._written:
        os.unlink(self._target)
    finally:
      os.close(self._descriptor)

  def write(self, record):
    """Appends `record` to the file as one line and fsyncs it.

    A line that fails to be written whole and synced is cut off again, so the
    file keeps exactly the records written before it.

    Raises:
      InvalidParameterError: for a record that is not a run record of the writer's task.
      ResultsFileError: if the line could not be written whole or synced.
    """
    if not _is_record(record) or record['task'] != self.task_name:
      raise errors.InvalidParameterError(
          f'{self.path}: can only append run records of task {self.task_name!r}'
          f' (dicts with keys {", ".join(RECORD_KEYS)}), got {record!r}')
    line = self._prefix + json.dumps({'task': record['task'], **record},
                                     allow_nan=False).encode() + NEWLINE
    try:
      if self._keep is not None:
        os.ftruncate(self._descriptor, self._keep)
      written = os.write(self._descriptor, line)
      if written != len(line):
        raise OSError(None, f'only {written} of {len(line)} bytes of the line were written')
      os.fsync(self._descriptor)
    except OSError as failure:
      self._keep = self._size  # the next write first cuts off whatever this one left
      try:
        os.ftruncate(self._descriptor, self._size)
      except OSError:
        pass  # left to the next write; a reader ignores a torn last line meanwhile
      kept = len(self.records) + self._written
      raise _file_error(
          f'{self.path}: a result could not be saved', failure,
          f'the file keeps the {kept} complete record{"" if kept == 1 else "s"} before it:'
          ' fix the cause, then resume') from None
    self._keep, self._prefix = None, b''
    self._size += len(line)
    self._written += 1

  def _check(self, content):
    """Sets `records` and the repairs due at the first write, or refuses `content`."""
    self._size = len(content)
    if not content:
      return
    if not self.resume:
      raise errors.InvalidParameterError(
          f'{self.path} already holds results: resume that sweep (resume=True, --resume)'
          ' or choose a new file')
    records, torn = _parse(self.path, content)
    for number, record in enumerate(records, start=1):
      if record['task'] != self.task_name:
        raise errors.InvalidParameterError(
            f'{self.path}, line {number}: a run of task {record["task"]!r}:'
            f' expected only runs of task {self.task_name!r}')
    self.records = records
    if torn:
      self._keep = self._size = len(content) - torn
    elif not content.endswith(NEWLINE):
      self._prefix = NEWLINE


def _check_regular(descriptor, path):
  """Raises `InvalidParameterError` unless `descriptor` is of a regular file: a device
  such as /dev/zero would be read forever."""
  mode = os.fstat(descriptor).st_mode
  if not stat.S_ISREG(mode):
    raise errors.InvalidParameterError(
        f'{path} is {outputs.kind(mode)}, not a regular file: results are kept in a regular'
        ' file (or a link to one)')


def _lock(descriptor, path):
  try:
    fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
  except BlockingIOError:
    raise errors.InvalidParameterError(
        f'{path} is in use by another sweep: wait for it to end, or choose another'
        ' file') from None


def _read_all(descriptor, path):
  chunks, offset = [], 0
  try:
    while chunk := os.pread(descriptor, READ_SIZE, offset):
      chunks.append(chunk)
      offset += len(chunk)
  except OSError as failure:
    raise _file_error(f'{path}: cannot read it', failure) from None
  return b''.join(chunks)


def _file_error(what, failure, advice=None):
  """Returns the `ResultsFileError` '<what> (<the failure's reason>)[; <advice>]'."""
  error = errors.ResultsFileError(f'{what} ({failure.strerror or failure})'
                                  + (f'; {advice}' if advice else ''))
  error.errno = failure.errno
  return error


def _parse(path, content):
  """Returns the records of `content` and the length of its torn last line (0 for none).

  Raises:
    InvalidParameterError: for a line that is neither a record nor a torn last line.
  """
  lines = content.split(NEWLINE)
  last = lines.pop()  # b'' when `content` ends with a newline
  records = [_record(path, number, line) for number, line in enumerate(lines, start=1)]
  if _is_torn(last):
    return records, len(last)
  if last:
    records.append(_record(path, len(lines) + 1, last))
  return records, 0


def _record(path, number, line):
  record = _json(line)
  if not _is_record(record):
    raise errors.InvalidParameterError(
        f'{path}, line {number}: not a sweep run record: expected a JSON object with'
        f' keys {", ".join(RECORD_KEYS)}, got {line[:EXCERPT_LENGTH]!r}')
  return record


def _is_record(value):
  return isinstance(value, dict) and all(key in value for key in RECORD_KEYS)


def _is_torn(line):
  """Returns whether `line` is the beginning of a record cut short (begun as records are)."""
  if not line:
    return False
  begun = line.startswith(RECORD_START) or RECORD_START.startswith(line)
  return begun and _json(line) is None


def _json(line):
  """Returns the JSON value of `line`, or None if it is not JSON."""
  try:
    return json.loads(line)
  except ValueError:
    return None


def json_form(value):
  """Returns `value` in the JSON form a results file stores it in.

  Tuples become lists, numpy scalars Python's bools, ints and floats, and an
  object with a `to_dict()` method (a composer) the JSON form of its dict.

  Raises:
    TypeError: for a value that is not a number, string, bool, None, such an
      object, or a list, tuple or dict (with string keys) of them.
  """
  if hasattr(value, 'to_dict'):
    return json_form(value.to_dict())
  if value is None or isinstance(value, str):
    return value
  if isinstance(value, (bool, np.bool_)):
    return bool(value)
  if isinstance(value, numbers.Integral):
    return int(value)
  if isinstance(value, numbers.Real):
    return float(value)
  if isinstance(value, (list, tuple)):
    return [json_form(item) for item in value]
  if isinstance(value, dict) and all(isinstance(key, str) for key in value):
    return {key: json_form(item) for key, item in value.items()}
  raise TypeError(f'{type(value).__name__} {value!r} has no JSON form')
