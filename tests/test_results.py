"""Results files: reading them, the writer's lock and checks, and `eval --out` refusing files."""

import errno
import json
import os
import re
import stat
import tempfile

import hypothesis
from hypothesis import strategies as st
import pytest

from cx4_suite import cli
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import results

SYSTEM_FOLDER = '/sys'  # a folder that not even root can create files in (Linux)
PROCESS_FOLDER = '/proc/1'  # read-only for root too: where a chmod'ed folder does not stop it


def _record(seed, task='track'):
  return {'task': task, 'params': {'kp': 800.0}, 'seed': seed, 'metrics': {'success': True},
          'wall_time': 0.1, 'error': None}


def _line(record):
  return json.dumps(record).encode() + b'\n'


def _old_file(path, content):
  """Writes `content` to `path` with an old mtime, so that any later write shows."""
  path.write_bytes(content)
  os.utime(path, ns=(10**18, 10**18))
  return path


def _untouched(path):
  return path.read_bytes(), path.stat().st_mtime_ns


def test_read_records_reads_every_line_and_a_last_one_without_newline(tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)) + _line(_record(1))[:-1])
  assert results.read_records(path) == [_record(0), _record(1)]


@pytest.mark.parametrize('torn', [b'{"task": "tr', b'{"ta', b'{'])
def test_read_records_ignores_a_torn_last_line(torn, tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)) + torn)
  assert results.read_records(path) == [_record(0)]


@pytest.mark.parametrize('content, number', [
    (b'[1, 2]\n', 1), (_line(_record(0)) + b'{"task": "track"}\n', 2),
    (_line(_record(0)) + b'hello', 2)])
def test_read_records_refuses_a_line_that_is_not_a_record(content, number, tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', content)
  with pytest.raises(errors.InvalidParameterError,
                     match=f'line {number}: not a sweep run record: expected a JSON object'
                           ' with keys task, params, seed, metrics'):
    results.read_records(path)


def test_a_writer_appends_one_line_per_record_to_a_new_file(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    assert writer.records == []
    writer.write(_record(0))
    writer.write(dict(reversed(_record(1).items())))
  lines = path.read_bytes().splitlines(keepends=True)
  assert lines[0] == _line(_record(0))
  assert lines[1].startswith(results.RECORD_START)  # 'task' first, whatever the dict's order
  assert results.read_records(path) == [_record(0), _record(1)]


def test_a_writer_that_writes_nothing_leaves_no_new_file(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track'):
    pass
  assert not path.exists()
  with pytest.raises(KeyError):
    with results.Writer(path, 'track', resume=True):
      raise KeyError('refused before any record')
  assert not path.exists()


def test_a_writer_keeps_an_existing_empty_file(tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', b'')
  with results.Writer(path, 'track'):
    pass
  assert path.read_bytes() == b''


def test_a_writer_refuses_a_record_of_another_task(tmp_path):
  with results.Writer(tmp_path / 'runs.jsonl', 'track') as writer:
    with pytest.raises(errors.InvalidParameterError, match="only append run records of task"
                                                           " 'track'"):
      writer.write(_record(0, task='hold'))


def test_without_resume_a_file_with_content_is_refused_and_left_as_it_was(tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)))
  before = _untouched(path)
  with pytest.raises(errors.InvalidParameterError,
                     match=re.escape(f'{path} already holds results: resume that sweep')):
    with results.Writer(path, 'track'):
      pass
  assert _untouched(path) == before


def test_resume_keeps_a_last_record_without_its_newline_and_adds_the_newline(tmp_path):
  kept = _line(_record(0)) + _line(_record(1))[:-1]
  path = _old_file(tmp_path / 'runs.jsonl', kept)
  before = _untouched(path)
  with results.Writer(path, 'track', resume=True) as writer:
    assert writer.records == [_record(0), _record(1)]
  assert _untouched(path) == before  # nothing written: nothing changed
  with results.Writer(path, 'track', resume=True) as writer:
    writer.write(_record(2))
  assert path.read_bytes() == kept + b'\n' + _line(_record(2))


def test_resume_drops_a_torn_last_line_at_the_first_write(tmp_path):
  kept = _line(_record(0))
  path = _old_file(tmp_path / 'runs.jsonl', kept + _line(_record(1))[:30])
  with results.Writer(path, 'track', resume=True) as writer:
    assert writer.records == [_record(0)]
    writer.write(_record(1))
    writer.write(_record(2))
  assert path.read_bytes() == kept + _line(_record(1)) + _line(_record(2))


def test_resume_of_a_file_holding_only_a_torn_line_starts_it_afresh(tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0))[:12])
  with results.Writer(path, 'track', resume=True) as writer:
    assert writer.records == []
    writer.write(_record(0))
  assert path.read_bytes() == _line(_record(0))


@pytest.mark.parametrize('content, message', [
    (b'notes about the robot', 'line 1: not a sweep run record'),
    (b'notes about the robot\n', 'line 1: not a sweep run record'),
    (b'first\nsecond\nthird\n', 'line 1: not a sweep run record'),
    (b'first\nsecond\nthird', 'line 1: not a sweep run record'),
    (_line(_record(0)) + b'[1, 2]\n' + _line(_record(1)),
     'line 2: not a sweep run record'),
    (b'junk\n' + _line(_record(1))[:20], 'line 1: not a sweep run record'),
    (_line(_record(0)) + b'{"task": "track"}', 'line 2: not a sweep run record'),
    (_line(_record(0)) + _line(_record(1, task='hold')),
     "line 2: a run of task 'hold': expected only runs of task 'track'"),
    (_line(_record(0, task='hold'))[:-1],
     "line 1: a run of task 'hold': expected only runs of task 'track'"),
])
def test_resume_refuses_other_content_and_leaves_it_byte_for_byte(content, message, tmp_path):
  path = _old_file(tmp_path / 'notes.txt', content)
  before = _untouched(path)
  with pytest.raises(errors.InvalidParameterError, match=re.escape(f'{path}, {message}')):
    with results.Writer(path, 'track', resume=True):
      pass
  assert _untouched(path) == before


def test_a_second_writer_is_refused_while_the_first_holds_the_lock(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as first:
    first.write(_record(0))
    for resume in (False, True):
      with pytest.raises(errors.InvalidParameterError,
                         match=re.escape(f'{path} is in use by another sweep')):
        with results.Writer(path, 'track', resume=resume):
          pass
    first.write(_record(1))
  with results.Writer(path, 'track', resume=True) as again:
    assert again.records == [_record(0), _record(1)]


def _unwritable(kind, tmp_path):
  """Returns a path that cannot be written: its folder missing, read-only, or a folder."""
  if kind == 'missing folder':
    return tmp_path / 'missing' / 'runs.jsonl'
  if kind == 'a folder':
    return tmp_path
  if kind == 'read-only folder':
    tmp_path.chmod(0o555)
    try:
      (tmp_path / 'probe').touch()
    except PermissionError:
      return tmp_path / 'runs.jsonl'
    (tmp_path / 'probe').unlink()
    tmp_path.chmod(0o755)
    return PROCESS_FOLDER + '/runs.jsonl'  # this user is root, with CAP_DAC_OVERRIDE
  if not os.path.isdir(SYSTEM_FOLDER):
    pytest.skip(f'no {SYSTEM_FOLDER} here')
  return SYSTEM_FOLDER + '/runs.jsonl'


UNWRITABLE = ['missing folder', 'a folder', 'read-only folder', 'system folder']
# Why the output-file policy refuses each of them, after '<option> <path>'.
UNWRITABLE_REASONS = (r'(: cannot write there \(.*\): expected a file in an existing, writable'
                      r' folder| is a folder, not a regular file: outputs are written to regular'
                      r' files \(or links to them\)| is on a file system that keeps nothing'
                      r' written to it \(such as /proc or /sys\): choose a regular file)')


@pytest.mark.parametrize('kind', UNWRITABLE)
def test_a_path_that_cannot_be_written_is_refused_naming_it(kind, tmp_path):
  path = _unwritable(kind, tmp_path)
  try:
    with pytest.raises(errors.InvalidParameterError,
                       match=f'^{re.escape(f"out {path}")}{UNWRITABLE_REASONS}$'):
      with results.Writer(path, 'track'):
        pass
  finally:
    tmp_path.chmod(0o755)
  assert not (tmp_path / 'missing').exists()


def _no_episodes(*args, **kwargs):
  raise AssertionError(f'an episode ran: {args} {kwargs}')


def test_eval_out_refuses_a_file_that_holds_anything_before_any_episode(
    capsys, tmp_path, monkeypatch):
  path = _old_file(tmp_path / 'eval.json', b'{"task": "track"}\n')
  before = _untouched(path)
  monkeypatch.setattr(evaluation, 'evaluate', _no_episodes)
  assert cli.main(['eval', 'track', '--out', str(path)]) == 1
  out, err = capsys.readouterr()
  assert out == ''
  assert err == (f'cx4-suite: error: --out {path} is not empty: choose a new file (nothing is'
                 ' overwritten)\n')
  assert _untouched(path) == before


@pytest.mark.parametrize('kind', UNWRITABLE)
def test_eval_out_refuses_a_path_that_cannot_be_written_before_any_episode(
    kind, capsys, tmp_path, monkeypatch):
  path = _unwritable(kind, tmp_path)
  monkeypatch.setattr(evaluation, 'evaluate', _no_episodes)
  try:
    assert cli.main(['eval', 'track', '--out', str(path)]) == 1
  finally:
    tmp_path.chmod(0o755)
  err = capsys.readouterr().err
  assert re.fullmatch(f'cx4-suite: error: {re.escape(f"--out {path}")}{UNWRITABLE_REASONS}\n',
                      err), err


def test_a_refused_eval_leaves_no_out_file(capsys, tmp_path):
  path = tmp_path / 'eval.json'
  assert cli.main(['eval', 'track', '--set', 'kp=-1', '--out', str(path)]) == 1
  assert 'kp must be' in capsys.readouterr().err
  assert not path.exists()


def test_eval_out_writes_an_existing_empty_file(capsys, tmp_path):
  path = _old_file(tmp_path / 'eval.json', b'')
  assert cli.main(['eval', 'track', '--out', str(path)]) == 0
  assert f'results written to {path}' in capsys.readouterr().out
  assert json.loads(path.read_text())['task'] == 'track'


DEVICES = ['/dev/null', '/dev/zero', '/dev/full']


def _no_reads(descriptor, *args):
  raise AssertionError(f'read from descriptor {descriptor}')  # /dev/zero would never end


@pytest.mark.parametrize('resume', [False, True])
@pytest.mark.parametrize('device', DEVICES)
def test_a_device_is_refused_naming_it_before_anything_is_read_or_written(device, resume,
                                                                          monkeypatch):
  if not os.path.exists(device):
    pytest.skip(f'no {device} here')
  written = f'out {device} is a character device, not a regular file: outputs are written to'
  read = f'{device} is a character device, not a regular file: results are kept in a regular'
  monkeypatch.setattr(os, 'pread', _no_reads)
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(written)}'):
    with results.Writer(device, 'track', resume=resume):
      pass
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(read)}'):
    results.read_records(device)


def test_a_named_pipe_and_a_folder_are_refused_without_waiting_for_a_writer(tmp_path,
                                                                            monkeypatch):
  pipe = tmp_path / 'runs.jsonl'
  os.mkfifo(pipe)
  monkeypatch.setattr(os, 'pread', _no_reads)
  for resume in (False, True):
    with pytest.raises(errors.InvalidParameterError,
                       match=re.escape(f'{pipe} is a named pipe, not a regular file')):
      with results.Writer(pipe, 'track', resume=resume):
        pass
  with pytest.raises(errors.InvalidParameterError,
                     match=re.escape(f'{tmp_path} is a folder, not a regular file')):
    results.read_records(tmp_path)


def test_a_missing_results_file_is_refused_naming_it(tmp_path):
  path = tmp_path / 'runs.jsonl'
  with pytest.raises(errors.InvalidParameterError,
                     match=re.escape(f'{path}: cannot read results there (No such file or'
                                     ' directory)')):
    results.read_records(path)


def test_a_link_to_a_file_not_yet_made_creates_it_and_stays_a_link(tmp_path):
  link, target = tmp_path / 'runs.jsonl', tmp_path / 'target.jsonl'
  link.symlink_to(target.name)
  with results.Writer(link, 'track'):
    pass
  assert link.is_symlink() and not target.exists()  # nothing written: nothing made
  with results.Writer(link, 'track') as writer:
    writer.write(_record(0))
  assert link.is_symlink() and target.read_bytes() == _line(_record(0))
  with results.Writer(link, 'track', resume=True) as writer:
    assert writer.records == [_record(0)]
    writer.write(_record(1))
  assert results.read_records(link) == [_record(0), _record(1)]


def test_a_link_to_a_device_is_refused_naming_the_link(tmp_path, monkeypatch):
  link = tmp_path / 'runs.jsonl'
  link.symlink_to('/dev/zero')
  monkeypatch.setattr(os, 'pread', _no_reads)
  with pytest.raises(errors.InvalidParameterError,
                     match=re.escape(f'{link} is a character device, not a regular file')):
    with results.Writer(link, 'track', resume=True):
      pass


def _failing(call, code, partial=False):
  """Returns a stand-in for os.write or os.fsync that fails with error `code` (None: a
  write that returns short), having written half of its bytes if `partial`."""
  write = os.write

  def fail(descriptor, *data):
    if partial:
      half = data[0][:len(data[0]) // 2]
      write(descriptor, half)
      if code is None:
        return len(half)
    raise OSError(code, os.strerror(code))
  return fail


FAULTS = {  # name: (the call that fails, its error number, whether part of the line is written)
    'ENOSPC on write': ('write', errno.ENOSPC, False),
    'ENOSPC on write, half written': ('write', errno.ENOSPC, True),
    'EIO on write, half written': ('write', errno.EIO, True),
    'a short write': ('write', None, True),
    'ENOSPC on fsync': ('fsync', errno.ENOSPC, False),
    'EIO on fsync': ('fsync', errno.EIO, False),
}


@pytest.mark.parametrize('fault', list(FAULTS.values()), ids=list(FAULTS))
def test_a_failed_write_or_fsync_loses_no_complete_record_and_says_why(fault, tmp_path,
                                                                       monkeypatch):
  call, code, partial = fault
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    writer.write(_record(0))
    writer.write(_record(1))
    kept = path.read_bytes()
    with monkeypatch.context() as patch:
      patch.setattr(os, call, _failing(call, code, partial))
      with pytest.raises(errors.ResultsFileError) as failure:
        writer.write(_record(2))
    assert isinstance(failure.value, OSError) and failure.value.errno == code
    reason = os.strerror(code) if code else 'only '
    assert str(failure.value).startswith(f'{path}: a result could not be saved ({reason}')
    assert 'the file keeps the 2 complete records before it: fix the cause, then resume' in str(
        failure.value)
    assert path.read_bytes() == kept
    writer.write(_record(2))  # the fault gone, the writer goes on
  assert path.read_bytes() == kept + _line(_record(2))


def test_a_failed_write_whose_line_cannot_be_cut_off_is_cut_off_at_the_next(tmp_path,
                                                                            monkeypatch):
  path = tmp_path / 'runs.jsonl'
  with results.Writer(path, 'track') as writer:
    writer.write(_record(0))
    kept = path.read_bytes()
    with monkeypatch.context() as patch:
      patch.setattr(os, 'write', _failing('write', errno.EIO, partial=True))
      patch.setattr(os, 'ftruncate', _failing('ftruncate', errno.EIO))
      with pytest.raises(errors.ResultsFileError, match='keeps the 1 complete record before it'):
        writer.write(_record(1))
    assert path.read_bytes().startswith(kept) and path.read_bytes() != kept
    assert results.read_records(path) == [_record(0)]  # the torn line is no record
    writer.write(_record(1))
  assert path.read_bytes() == kept + _line(_record(1))


def test_a_failed_first_write_of_a_resume_keeps_the_file_and_its_repairs(tmp_path, monkeypatch):
  old = _line(_record(0)) + _line(_record(1))[:-1]  # its last newline missing
  path = _old_file(tmp_path / 'runs.jsonl', old + b'\n' + _line(_record(2))[:20])  # torn
  with results.Writer(path, 'track', resume=True) as writer:
    with monkeypatch.context() as patch:
      patch.setattr(os, 'fsync', _failing('fsync', errno.EIO))
      with pytest.raises(errors.ResultsFileError, match='keeps the 2 complete records'):
        writer.write(_record(2))
    assert path.read_bytes() == old + b'\n'
    assert results.read_records(path) == [_record(0), _record(1)]
    writer.write(_record(2))
  assert path.read_bytes() == old + b'\n' + _line(_record(2))


def test_a_read_only_file_system_refuses_the_file_and_leaves_it(tmp_path, monkeypatch):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)))
  before = _untouched(path)
  open_file = os.open

  def read_only(name, flags, *mode):
    if flags & (os.O_RDWR | os.O_WRONLY | os.O_CREAT):
      raise OSError(errno.EROFS, os.strerror(errno.EROFS))
    return open_file(name, flags, *mode)
  monkeypatch.setattr(os, 'open', read_only)
  for resume in (False, True):
    with pytest.raises(errors.InvalidParameterError,
                       match=re.escape(f'out {path}: cannot write there (Read-only file'
                                       ' system)')):
      with results.Writer(path, 'track', resume=resume):
        pass
  assert results.read_records(path) == [_record(0)]
  assert _untouched(path) == before


def test_a_results_file_in_a_read_only_folder_is_resumed_and_keeps_its_records(tmp_path):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)))
  tmp_path.chmod(0o555)
  try:
    with results.Writer(path, 'track', resume=True) as writer:
      assert writer.records == [_record(0)]
      writer.write(_record(1))
  finally:
    tmp_path.chmod(0o755)
  assert path.read_bytes() == _line(_record(0)) + _line(_record(1))


def test_a_read_error_is_a_results_file_error_naming_the_file(tmp_path, monkeypatch):
  path = _old_file(tmp_path / 'runs.jsonl', _line(_record(0)))
  monkeypatch.setattr(os, 'pread', _failing('pread', errno.EIO))
  with pytest.raises(errors.ResultsFileError,
                     match=re.escape(f'{path}: cannot read it (Input/output error)')):
    results.read_records(path)
  with pytest.raises(errors.ResultsFileError, match=re.escape(f'{path}: cannot read it')):
    with results.Writer(path, 'track', resume=True):
      pass
  monkeypatch.undo()
  assert path.read_bytes() == _line(_record(0))


PATH_PROPERTY = hypothesis.settings(max_examples=60, deadline=None, derandomize=True,
                                    database=None,
                                    suppress_health_check=list(hypothesis.HealthCheck))
names = st.text(st.characters(blacklist_characters='/\0', blacklist_categories=('Cs',)),
                min_size=1, max_size=12).filter(lambda name: name not in ('.', '..'))
lines = st.one_of(
    st.integers(0, 3).map(lambda seed: _line(_record(seed))),
    st.integers(0, 3).map(lambda seed: _line(_record(seed, task='hold'))),
    st.integers(1, 60).map(lambda length: _line(_record(9))[:length]),  # torn
    st.binary(max_size=12), st.just(b'[1, 2]\n'), st.just(b'\n'))
PATH_KINDS = ('new file', 'file', 'folder', 'missing folder', 'dangling link', 'link to a file',
              'link loop', 'named pipe', '/dev/null', '/dev/zero', '/dev/full')


def _make_path(kind, folder, name, content):
  """Makes a results path of `kind` named `name` in `folder`; returns it."""
  path = os.path.join(folder, name)
  if kind in ('file', 'link to a file'):
    with open(path + '.target' if kind == 'link to a file' else path, 'wb') as made:
      made.write(content)
  if kind == 'link to a file':
    os.symlink(path + '.target', path)
  elif kind == 'folder':
    os.mkdir(path)
  elif kind == 'missing folder':
    path = os.path.join(path, 'runs.jsonl')
  elif kind == 'dangling link':
    os.symlink(os.path.join(folder, 'made later'), path)
  elif kind == 'link loop':
    os.symlink(path, path)
  elif kind == 'named pipe':
    os.mkfifo(path)
  elif kind.startswith('/dev/'):
    path = kind
  return path


def _bytes(path):
  return open(path, 'rb').read() if os.path.isfile(path) else None


@PATH_PROPERTY
@hypothesis.given(kind=st.sampled_from(PATH_KINDS), name=names, resume=st.booleans(),
                  content=st.lists(lines, max_size=4).map(b''.join))
def test_property_a_results_path_is_written_or_refused_naming_it_and_losing_nothing(
    kind, name, resume, content):
  with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
    patch.setattr(os, 'pread', _reads_of_regular_files_only)
    path = _make_path(kind, folder, name, content)
    before = _bytes(path)
    try:
      with results.Writer(path, 'track', resume=resume) as writer:
        kept = list(writer.records)
        writer.write(_record(5))
    except errors.Cx4Error as error:
      assert str(error).startswith((path, f'out {path}')), str(error)
      assert _bytes(path) == before  # a refused file is left byte for byte
    else:
      assert results.read_records(path) == kept + [_record(5)]
      assert before is None or _bytes(path).startswith(before[:len(before) - len(
          before.rpartition(b'\n')[2])])  # every complete line kept
    try:
      records = results.read_records(path)
    except errors.Cx4Error as error:
      assert str(error).startswith(path), str(error)
    else:
      assert all(record['task'] in ('track', 'hold') for record in records)


def _reads_of_regular_files_only(descriptor, *args):
  if not stat.S_ISREG(os.fstat(descriptor).st_mode):
    raise AssertionError(f'read from descriptor {descriptor}, not a regular file')
  return _pread(descriptor, *args)


_pread = os.pread
