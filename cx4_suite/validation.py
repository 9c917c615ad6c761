"""Argument checks shared by composers and tasks: each names the bad value and what is allowed.

Every check raises `errors.InvalidParameterError` with the parameter's name,
the requirement and the value, so that `renamed` can report a composer's
argument under the task keyword a user typed (`object_half`, not `half_size`).
Numbers are Python or numpy reals; bools, strings and complex numbers are not
numbers here, even where Python would convert them, and a number too large for
a float (`10**400`) is refused like any other out of range. The checks run
where input enters (a task or composer being made), never per step.
"""

import contextlib
import functools
import inspect
import math
import numbers
import os
import sys

import numpy as np

from cx4_suite import errors

_REAL_KINDS = 'iuf'  # numpy dtype kinds of real numbers: signed, unsigned, floating
_REAL_OR_ARRAY = 'must be a real number or an array of real numbers without NaN'


def invalid(name, requirement, value, got=None):
  """Returns the error for parameter `name`: '<name> <requirement>, got <got>', where `got`
  describes the value (default: `shown(value)`)."""
  return errors.InvalidParameterError(
      f'{name} {requirement}, got {shown(value) if got is None else got}', parameter=name,
      requirement=requirement, value=value)


def shown(value):
  """Returns `repr(value)` for a message, an integer beyond float range given by its length
  instead (repr refuses one of more than 4300 digits), in lists and tuples too."""
  if (isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
      and abs(value) > sys.float_info.max):
    digits = math.floor(math.log10(abs(value))) + 1  # or one too many, just below a power of 10
    return f'an integer of {digits - (10**(digits - 1) > abs(value))} digits'
  if type(value) in (list, tuple):
    entries = [shown(entry) for entry in value]
    if type(value) is list:
      return f'[{", ".join(entries)}]'
    return f'({", ".join(entries)}{"," if len(entries) == 1 else ""})'
  return repr(value)


@contextlib.contextmanager
def renamed(name):
  """Reports a check's failure inside the block under the parameter name `name`."""
  try:
    yield
  except errors.InvalidParameterError as error:
    if error.requirement is None:
      raise
    raise invalid(name, error.requirement, error.value) from None


def is_real(value):
  """Whether `value` is a real number: not a bool, string or complex number."""
  return type(value) is float or (
      isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)))


def finite_number(value):
  """Returns `value` as a float if it is a finite real number, else None."""
  if type(value) is float:  # the common case, without the checks below
    return value if math.isfinite(value) else None
  if not is_real(value):
    return None
  try:
    number = float(value)
  except OverflowError:
    return None
  return number if math.isfinite(number) else None


def number_in_range(name, value, low, high, low_inclusive=False, high_inclusive=True):
  """Returns `value` as a float if it is a finite real number in the given interval.

  Args:
    name: The parameter's name, used in the error message.
    value: The value to check.
    low: Lower bound, or None for no bound.
    high: Upper bound, or None for no bound.
    low_inclusive: Whether `low` itself is allowed.
    high_inclusive: Whether `high` itself is allowed.

  Raises:
    InvalidParameterError: if the value is not a finite number in range.
  """
  number = finite_number(value)
  if (number is None
      or (low is not None and (number < low if low_inclusive else number <= low))
      or (high is not None and (number > high if high_inclusive else number >= high))):
    bounds = _bounds_text(low, high, low_inclusive, high_inclusive)
    raise invalid(name, f'must be a finite number{bounds}', value)
  return number


def positive(name, value, high=None):
  """Returns `value` as a float if it is finite, > 0 and at most `high`."""
  return number_in_range(name, value, 0.0, high)


def non_negative(name, value):
  """Returns `value` as a float if it is finite and >= 0."""
  return number_in_range(name, value, 0.0, None, low_inclusive=True)


def integer(name, value, low, high=None):
  """Returns `value` as an int if it is an integer (Python or numpy, not a bool) of at least
  `low` and at most `high` (None: no upper bound)."""
  if (isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral)
      or value < low or (high is not None and value > high)):
    most = '' if high is None else f' and at most {high}'
    raise invalid(name, f'must be an integer >= {low}{most}', value)
  return int(value)


def real_scalar(name, value):
  """Returns `value` as a float if it is a real scalar (one `is_real` accepts) and not NaN,
  or None if it is no real scalar (an array, say); inf is allowed."""
  if type(value) is float:  # the common case, without the check of the type
    number = value
  elif is_real(value):
    number = float(value)
  else:
    return None
  if math.isnan(number):
    raise invalid(name, _REAL_OR_ARRAY, value)
  return number


def real_array(name, value):
  """Returns an array-like of real numbers as a float64 array if it holds no NaN; inf is
  allowed."""
  try:
    array = np.asarray(value)
  except ValueError:
    raise invalid(name, _REAL_OR_ARRAY, value) from None
  if array.dtype.kind not in _REAL_KINDS:
    raise invalid(name, _REAL_OR_ARRAY, value, f'{shown(value)} (dtype {array.dtype})')
  array = array.astype(np.float64, copy=False)
  nan_count = int(np.count_nonzero(np.isnan(array)))
  if nan_count:
    raise invalid(name, _REAL_OR_ARRAY, value,
                  f'{nan_count} NaN value(s) in an array of shape {array.shape}')
  return array


def boolean(name, value):
  """Returns `value` as a bool if it is one (Python or numpy); 1, 1.0 and 'yes' are not."""
  if not isinstance(value, (bool, np.bool_)):
    raise invalid(name, 'must be True or False', value)
  return bool(value)


def vector(name, value, size, low=None, high=None):
  """Returns `value` as a float array of `size` finite real entries (any number of them for
  a `size` of None), each within [low, high].

  Raises:
    InvalidParameterError: on a wrong length, a nested or ragged sequence, a string,
      bool or complex entry, NaN, inf or a value out of bounds.
  """
  if size is None:
    requirement = 'must be a 1-D sequence of finite real numbers'
    size = len(value) if _ndim(value) == 1 else None
  else:
    requirement = f'must be {size} finite real numbers'
  if isinstance(value, (str, bytes, dict)) or _ndim(value) != 1:
    raise invalid(name, requirement, value)
  if isinstance(value, np.ndarray):
    if value.dtype.kind not in _REAL_KINDS:
      raise invalid(name, requirement, value)
  elif not all(is_real(entry) for entry in value):
    raise invalid(name, requirement, value)
  try:
    array = np.array(value, dtype=float)
  except OverflowError:
    raise invalid(name, requirement, value) from None
  if array.shape != (size,) or not np.all(np.isfinite(array)):
    raise invalid(name, requirement, value)
  low_array = np.broadcast_to(-np.inf if low is None else low, (size,))
  high_array = np.broadcast_to(np.inf if high is None else high, (size,))
  if np.any(array < low_array) or np.any(array > high_array):
    bounds = ', '.join(f'[{lo:g}, {hi:g}]' for lo, hi in zip(low_array, high_array))
    raise invalid(name, f'must lie within {bounds} per entry', value)
  return array


def choice(name, value, allowed):
  """Returns `value` if it is one of the strings `allowed`."""
  if not isinstance(value, str) or value not in allowed:
    raise invalid(name, f'must be one of {", ".join(map(repr, allowed))}', value)
  return value


def keyword_dict(name, value):
  """Returns a copy of `value`, a dict of keyword arguments (str keys), or {} for None."""
  if value is None:
    return {}
  if not isinstance(value, dict):
    raise invalid(name, 'must be None or a dict of keyword arguments (parameter name ->'
                        ' value)', value)
  for key in value:
    if not isinstance(key, str):
      raise invalid(name, 'must have parameter names (str) as keys', value,
                    f'the key {shown(key)}')
  return dict(value)


def keywords(what, kwargs, parameters):
  """Raises `UnknownParameterError` for a keyword of `kwargs` that is not in `parameters`,
  naming `what` ("task 'reach'"), the unknown ones and those it takes."""
  unknown = sorted(key for key in kwargs if key not in parameters)
  if unknown:
    raise errors.UnknownParameterError(
        f'{what} has no parameter {", ".join(map(repr, unknown))};'
        f' valid parameters: {", ".join(parameters)}')


def known_keywords(what):
  """Returns a decorator that makes a function refuse, by `keywords`, a keyword argument it
  does not take (naming `what` and the ones it takes) instead of Python's `TypeError`;
  its signature is kept (`inspect.signature` reads the function's own)."""

  def decorator(function):
    parameters = inspect.signature(function).parameters

    @functools.wraps(function)
    def checked(*args, **kwargs):
      keywords(what, kwargs, parameters)
      return function(*args, **kwargs)

    return checked

  return decorator


def path(name, value):
  """Returns `value` if it is a path (str, bytes or os.PathLike)."""
  if not isinstance(value, (str, bytes, os.PathLike)):
    raise invalid(name, 'must be a path (str, bytes or os.PathLike)', value)
  return value


def duration(name, value, step, high, allow_zero=False):
  """Returns `value` (s) if it is a whole number of `step`-long control steps up to `high`.

  A duration of a fraction of a step, or between two whole numbers of steps,
  would be rounded by the controller; it is refused instead, naming the
  nearest durations that are allowed.
  """
  smallest = 0.0 if allow_zero else step
  seconds = number_in_range(name, value, smallest, high, low_inclusive=True)
  steps = seconds / step
  if abs(steps - round(steps)) > 1e-6:
    below, above = math.floor(steps) * step, math.ceil(steps) * step
    nearest = ' or '.join(f'{t:g}' for t in (below, above) if (t > 0 or allow_zero) and t <= high)
    raise invalid(name, f'must be a whole number of {step:g} s control steps'
                        f' (for example {nearest})', value)
  return seconds


def _ndim(value):
  """Returns the number of dimensions of `value` as an array, or None if it is ragged."""
  try:
    return np.ndim(value)
  except ValueError:
    return None


def _bounds_text(low, high, low_inclusive, high_inclusive):
  """Returns ' in [low, high]' with the interval's brackets, ' > low' (or >=, <, <=) for a
  bound on one side, or '' for none."""
  if low is not None and high is not None:
    left = '[' if low_inclusive else '('
    right = ']' if high_inclusive else ')'
    return f' in {left}{low:g}, {high:g}{right}'
  if low is not None:
    return f' {">=" if low_inclusive else ">"} {low:g}'
  if high is not None:
    return f' {"<=" if high_inclusive else "<"} {high:g}'
  return ''
