"""The output-file policy: where cx4_suite writes, and what it refuses to write to.

One policy for every file the package writes: `cx4-suite eval --out`'s JSON,
a sweep's results (`results.Writer`), a figure (`plots`), an image or video
(`render`), and a Minari dataset's folder (`demos`):

* An output is a path (str, bytes or os.PathLike); a symbolic link is
  followed, and its missing target created.
* What already exists there must be a regular file on a file system that keeps
  what is written to it: a folder, a device (`/dev/null`, `/dev/full`), a named
  pipe, a socket, or a file of /proc or /sys is refused, naming the path and
  what it is, without opening it for writing (a named pipe would wait for a
  reader for ever).
* It must be empty (nothing is overwritten), unless it is appended to (a
  sweep's `resume`, which checks what it holds itself).
* A new file's folder must exist and be writable.

All of this is checked before any work starts (an episode, a sweep's first
run). A write that fails afterwards (a full disk, an I/O error) raises
`errors.OutputFileError` naming the path and the cause, and a file created
for the output is removed again if the work fails.
"""

import contextlib
import json
import os
import stat

from cx4_suite import errors
from cx4_suite import validation

FILE_MODE = 0o644  # permissions of a new output file
FILE_KINDS = ((stat.S_ISDIR, 'a folder'), (stat.S_ISCHR, 'a character device'),
              (stat.S_ISBLK, 'a block device'), (stat.S_ISFIFO, 'a named pipe'),
              (stat.S_ISSOCK, 'a socket'))  # what a path that is not a regular file is
# Opening never waits (a named pipe without a reader) and never makes a terminal ours.
OPEN_FLAGS = os.O_NONBLOCK | os.O_NOCTTY


def kind(mode):
  """Returns what a file of `st_mode` `mode` is, for a message: 'a named pipe', ..."""
  if stat.S_ISREG(mode):
    return 'a regular file'
  return next((name for test, name in FILE_KINDS if test(mode)), 'not a file')


def check(path, parameter='out', append=False):
  """Returns `path` as a str after checking it is somewhere an output may be written.

  Nothing is created or opened for writing (see the module docstring for the policy).

  Raises:
    InvalidParameterError: naming `parameter`, the path and why it is refused.
  """
  path = _text(path, parameter)
  target = os.path.realpath(path)
  try:
    status = os.stat(target)
  except FileNotFoundError:
    _check_folder(os.path.dirname(target) or '.', path, parameter)
    return path
  except OSError as failure:
    raise _unwritable(path, parameter, failure) from None
  _check_status(status, path, parameter, append)
  _check_stores(os.statvfs(target), path, parameter)
  return path


def open_output(path, parameter='out', append=False, flags=os.O_WRONLY):
  """Opens the output `path` with `flags` (os.O_WRONLY, or os.O_RDWR | os.O_APPEND ...),
  creating it if missing, and returns (descriptor, created).

  The policy is checked on the path first, then again on the opened file, so a
  file swapped in between is refused too; a refused file created here is removed.

  Raises:
    InvalidParameterError: as `check`.
  """
  path = check(path, parameter, append)
  target = os.path.realpath(path)
  try:
    try:
      descriptor = os.open(target, flags | OPEN_FLAGS | os.O_CREAT | os.O_EXCL, FILE_MODE)
      created = True
    except FileExistsError:
      descriptor, created = os.open(target, flags | OPEN_FLAGS), False
  except OSError as failure:
    raise _unwritable(path, parameter, failure) from None
  try:
    _check_status(os.fstat(descriptor), path, parameter, append)
    _check_stores(os.fstatvfs(descriptor), path, parameter)
  except BaseException:
    os.close(descriptor)
    if created:
      os.unlink(target)
    raise
  return descriptor, created


@contextlib.contextmanager
def new_file(path, parameter='out'):
  """Yields `path` (a str) created empty, for a writer that opens it by name (matplotlib,
  imageio, `write_json`), after checking the policy; None for a `path` of None.

  The file is removed if the block raises (emptied again, if it was an empty file
  before); an `OSError` in the block becomes an `errors.OutputFileError` naming the
  path.

  Raises:
    InvalidParameterError: as `check`, before the block runs.
    OutputFileError: for a write that failed in the block.
  """
  if path is None:
    yield None
    return
  path = _text(path, parameter)
  descriptor, created = open_output(path, parameter)
  os.close(descriptor)
  try:
    yield path
  except BaseException as failure:
    _undo(os.path.realpath(path), created)
    if isinstance(failure, OSError) and not isinstance(failure, errors.Cx4Error):
      raise write_error(path, parameter, failure) from failure
    raise


def write_json(path, value, parameter='out'):
  """Writes `value` as indented JSON to the file `path` (made by `new_file`).

  Raises:
    OutputFileError: for a write that failed, naming the path.
  """
  try:
    with open(path, 'w', encoding='utf-8') as out:
      json.dump(value, out, indent=2)
      out.write('\n')
  except OSError as failure:
    raise write_error(path, parameter, failure) from failure


def check_new_folder(path, parameter):
  """Returns `path` as a str if it does not exist and its nearest existing ancestor is a
  writable folder on a file system that keeps what is written (a dataset's folder).

  Raises:
    InvalidParameterError: for a path that exists, or a folder that cannot be made there.
  """
  path = _text(path, parameter)
  target = os.path.realpath(path)
  if os.path.lexists(target):
    raise validation.invalid(parameter, 'must be a new folder (nothing is overwritten)', path,
                             f'{path!r}, which exists')
  ancestor = os.path.dirname(target)
  while not os.path.exists(ancestor):
    ancestor = os.path.dirname(ancestor)
  _check_folder(ancestor, path, parameter)
  return path


def write_error(path, parameter, failure):
  """Returns the `errors.OutputFileError` of a failed write to the output `path`."""
  error = errors.OutputFileError(
      f'{parameter} {os.fsdecode(path)}: writing failed ({failure.strerror or failure})')
  error.errno = getattr(failure, 'errno', None)
  return error


def _text(path, parameter):
  path = os.fsdecode(os.fspath(validation.path(parameter, path)))
  if not path or '\0' in path:
    raise validation.invalid(parameter, 'must be a path (str, bytes or os.PathLike)', path)
  return path


def _check_status(status, path, parameter, append):
  if not stat.S_ISREG(status.st_mode):
    raise errors.InvalidParameterError(
        f'{parameter} {path} is {kind(status.st_mode)}, not a regular file: outputs are'
        ' written to regular files (or links to them)', parameter=parameter, value=path)
  if status.st_size and not append:
    raise errors.InvalidParameterError(
        f'{parameter} {path} is not empty: choose a new file (nothing is overwritten)',
        parameter=parameter, value=path)


def _check_stores(status, path, parameter):
  """Refuses a file system of no blocks: /proc and /sys keep nothing written to them."""
  if status.f_blocks == 0:
    raise errors.InvalidParameterError(
        f'{parameter} {path} is on a file system that keeps nothing written to it (such as'
        ' /proc or /sys): choose a regular file', parameter=parameter, value=path)


def _check_folder(folder, path, parameter):
  """Refuses to create `path` in `folder` unless it is an existing, writable folder."""
  try:
    status = os.stat(folder)
  except OSError as failure:
    raise _unwritable(path, parameter, failure) from None
  if not stat.S_ISDIR(status.st_mode):
    raise _unwritable(path, parameter, OSError(None, f'{folder} is {kind(status.st_mode)}'))
  if not os.access(folder, os.W_OK | os.X_OK):
    raise _unwritable(path, parameter, OSError(None, f'{folder} is not writable'))
  _check_stores(os.statvfs(folder), path, parameter)


def _unwritable(path, parameter, failure):
  return errors.InvalidParameterError(
      f'{parameter} {path}: cannot write there ({failure.strerror or failure}): expected a'
      ' file in an existing, writable folder', parameter=parameter, value=path)


def _undo(target, created):
  """Removes a file created for an output, or empties one that was empty before."""
  with contextlib.suppress(OSError):
    if created:
      os.unlink(target)
    else:
      os.truncate(target, 0)
