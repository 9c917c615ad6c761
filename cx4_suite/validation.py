"""Argument checks shared by composers and tasks: each names the bad value and what is allowed."""

import math
import numbers

import numpy as np

from cx4_suite import errors


def number_in_range(name, value, low, high, low_inclusive=False, high_inclusive=True):
  """Returns `value` as a float if it is a finite real number in the given interval.

  Args:
    name: The parameter's name, used in the error message.
    value: The value to check. Booleans are rejected.
    low: Lower bound, or None for no bound.
    high: Upper bound, or None for no bound.
    low_inclusive: Whether `low` itself is allowed.
    high_inclusive: Whether `high` itself is allowed.

  Raises:
    InvalidParameterError: if the value is not a finite number in range.
  """
  allowed = _interval_text(low, high, low_inclusive, high_inclusive)
  if isinstance(value, bool) or not isinstance(value, numbers.Real):
    raise errors.InvalidParameterError(
        f'{name} must be a number in {allowed}, got {value!r}')
  value = float(value)
  too_low = low is not None and (value < low or (value == low and not low_inclusive))
  too_high = high is not None and (value > high or (value == high and not high_inclusive))
  if not math.isfinite(value) or too_low or too_high:
    raise errors.InvalidParameterError(
        f'{name} must be a finite number in {allowed}, got {value!r}')
  return value


def positive(name, value, high=None):
  """Returns `value` as a float if it is finite, > 0 and at most `high`."""
  return number_in_range(name, value, 0.0, high)


def vector(name, value, size, low=None, high=None):
  """Returns `value` as a float array of `size` finite entries, each within [low, high].

  Raises:
    InvalidParameterError: on a wrong length, a non-number, NaN, inf or a value out of bounds.
  """
  try:
    array = np.asarray(value, dtype=float)
  except (TypeError, ValueError):
    raise errors.InvalidParameterError(
        f'{name} must be {size} numbers, got {value!r}') from None
  if array.shape != (size,):
    raise errors.InvalidParameterError(
        f'{name} must be {size} numbers, got {value!r}')
  if not np.all(np.isfinite(array)):
    raise errors.InvalidParameterError(
        f'{name} must be finite, got {value!r}')
  low_array = np.broadcast_to(-np.inf if low is None else low, (size,))
  high_array = np.broadcast_to(np.inf if high is None else high, (size,))
  if np.any(array < low_array) or np.any(array > high_array):
    bounds = ', '.join(
        f'[{lo:g}, {hi:g}]' for lo, hi in zip(low_array, high_array))
    raise errors.InvalidParameterError(
        f'{name} must lie within {bounds} per entry, got {value!r}')
  return array


def choice(name, value, allowed):
  """Returns `value` if it is one of `allowed`."""
  if value not in allowed:
    raise errors.InvalidParameterError(
        f'{name} must be one of {sorted(allowed)}, got {value!r}')
  return value


def _interval_text(low, high, low_inclusive, high_inclusive):
  left = '[' if low_inclusive else '('
  right = ']' if high_inclusive else ')'
  low_text = '-inf' if low is None else f'{low:g}'
  high_text = 'inf' if high is None else f'{high:g}'
  return f'{left}{low_text}, {high_text}{right}'
