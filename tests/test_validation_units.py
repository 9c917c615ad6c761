"""Each check of cx4_suite/validation.py at its edges: the value just inside a bound taken, the
one just outside refused, and the whole message that names the parameter, the requirement
and the value."""

import math
import pathlib
import sys

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import validation


def _refusal(check, *args, **kwargs):
  """Returns the InvalidParameterError `check(*args, **kwargs)` raises."""
  with pytest.raises(errors.InvalidParameterError) as refused:
    check(*args, **kwargs)
  return refused.value


# The error and its message

def test_invalid_names_the_parameter_the_requirement_and_the_value():
  error = validation.invalid('kp', 'must be positive', -1.0)
  assert str(error) == 'kp must be positive, got -1.0'
  assert (error.parameter, error.requirement, error.value) == ('kp', 'must be positive', -1.0)
  assert str(validation.invalid('kp', 'must be positive', -1.0, got='minus one')) == (
      'kp must be positive, got minus one')


@pytest.mark.parametrize('value, text', [
    (10**400, 'an integer of 401 digits'),
    (-10**400, 'an integer of 401 digits'),
    (10**400 - 1, 'an integer of 400 digits'),
    (10**309, 'an integer of 310 digits'),
    (10**308, '1' + '0' * 308),
    (int(sys.float_info.max), repr(int(sys.float_info.max))),
    (int(sys.float_info.max) + 1, 'an integer of 309 digits'),
    ([1, 10**400], '[1, an integer of 401 digits]'),
    ((10**400,), '(an integer of 401 digits,)'),
    ((1, 2), '(1, 2)'),
    ((), '()'),
    ([], '[]'),
    (True, 'True'),
    ('a', "'a'"),
])
def test_shown_gives_huge_integers_by_their_length(value, text):
  assert validation.shown(value) == text


def test_renamed_reports_under_the_users_name_and_lets_other_errors_through():
  with pytest.raises(errors.InvalidParameterError) as refused:
    with validation.renamed('object_half'):
      validation.positive('half_size', -2.0)
  assert str(refused.value) == 'object_half must be a finite number > 0, got -2.0'
  assert refused.value.parameter == 'object_half' and refused.value.value == -2.0
  assert refused.value.__cause__ is None and refused.value.__suppress_context__
  plain = errors.InvalidParameterError('a message of its own')
  with pytest.raises(errors.InvalidParameterError) as kept:
    with validation.renamed('object_half'):
      raise plain
  assert kept.value is plain
  with validation.renamed('object_half'):
    pass


# Numbers

@pytest.mark.parametrize('value, real', [
    (1.5, True), (2, True), (np.float32(1.0), True), (np.int8(3), True), (np.uint8(3), True),
    (True, False), (np.bool_(True), False), ('1', False), (1 + 0j, False), (None, False),
])
def test_is_real(value, real):
  assert validation.is_real(value) is real


@pytest.mark.parametrize('value, number', [
    (1.5, 1.5), (2, 2.0), (np.float32(0.5), 0.5), (-3, -3.0),
    (math.inf, None), (-math.inf, None), (math.nan, None), (10**400, None), ('1', None),
    (True, None), (np.float64(math.inf), None), (np.float32(math.nan), None),
])
def test_finite_number(value, number):
  assert validation.finite_number(value) == number
  if number is not None:
    assert type(validation.finite_number(value)) is float


@pytest.mark.parametrize('value, low, high, low_inclusive, high_inclusive, taken', [
    (0.5, 0.5, 1.0, True, True, True),
    (0.5, 0.5, 1.0, False, True, False),
    (0.4999, 0.5, 1.0, True, True, False),
    (1.0, 0.5, 1.0, True, True, True),
    (1.0, 0.5, 1.0, True, False, False),
    (1.0001, 0.5, 1.0, True, True, False),
    (0.9999, 0.5, 1.0, False, False, True),
    (0.5001, 0.5, 1.0, False, False, True),
    (-5.0, None, 1.0, False, True, True),
    (5.0, 0.5, None, False, True, True),
    (-1e300, None, None, False, True, True),
])
def test_number_in_range_just_inside_and_just_outside(value, low, high, low_inclusive,
                                                      high_inclusive, taken):
  if taken:
    assert validation.number_in_range('x', value, low, high, low_inclusive,
                                      high_inclusive) == value
  else:
    with pytest.raises(errors.InvalidParameterError):
      validation.number_in_range('x', value, low, high, low_inclusive, high_inclusive)


@pytest.mark.parametrize('low, high, low_inclusive, high_inclusive, text', [
    (0.0, 1.0, False, True, 'x must be a finite number in (0, 1], got 7.0'),
    (0.0, 1.0, True, False, 'x must be a finite number in [0, 1), got 7.0'),
    (0.0, 1.0, True, True, 'x must be a finite number in [0, 1], got 7.0'),
    (0.0, 1.0, False, False, 'x must be a finite number in (0, 1), got 7.0'),
    (8.0, None, False, True, 'x must be a finite number > 8, got 7.0'),
    (8.0, None, True, True, 'x must be a finite number >= 8, got 7.0'),
    (None, 6.5, False, True, 'x must be a finite number <= 6.5, got 7.0'),
    (None, 6.5, False, False, 'x must be a finite number < 6.5, got 7.0'),
])
def test_number_in_range_states_its_interval(low, high, low_inclusive, high_inclusive, text):
  assert str(_refusal(validation.number_in_range, 'x', 7.0, low, high, low_inclusive,
                      high_inclusive)) == text


def test_number_in_range_with_no_bounds_refuses_only_what_is_not_finite():
  assert str(_refusal(validation.number_in_range, 'x', math.nan, None, None)) == (
      'x must be a finite number, got nan')
  assert validation.number_in_range('x', -7, None, None) == -7.0


def test_positive_and_non_negative_at_zero_and_at_their_top():
  assert validation.positive('v', 1e-12) == 1e-12
  assert str(_refusal(validation.positive, 'v', 0.0)) == 'v must be a finite number > 0, got 0.0'
  assert validation.positive('v', 2.0, high=2.0) == 2.0
  assert str(_refusal(validation.positive, 'v', 2.0001, high=2.0)) == (
      'v must be a finite number in (0, 2], got 2.0001')
  assert validation.non_negative('d', 0.0) == 0.0
  assert str(_refusal(validation.non_negative, 'd', -1e-12)) == (
      'd must be a finite number >= 0, got -1e-12')


@pytest.mark.parametrize('value, low, high, taken', [
    (3, 3, None, True), (2, 3, None, False), (5, 3, 5, True), (6, 3, 5, False),
    (np.int32(4), 3, 5, True), (np.uint8(4), 3, 5, True), (10**400, 3, None, True),
])
def test_integer_at_its_bounds(value, low, high, taken):
  if taken:
    assert validation.integer('n', value, low, high) == value
    assert type(validation.integer('n', value, low, high)) is int
  else:
    with pytest.raises(errors.InvalidParameterError):
      validation.integer('n', value, low, high)


def test_integer_states_its_bounds():
  assert str(_refusal(validation.integer, 'n', 2, 3)) == 'n must be an integer >= 3, got 2'
  assert str(_refusal(validation.integer, 'n', 6, 3, 5)) == (
      'n must be an integer >= 3 and at most 5, got 6')
  assert str(_refusal(validation.integer, 'n', True, 0)) == 'n must be an integer >= 0, got True'


def test_real_scalar_takes_reals_and_infinity_refuses_nan_and_passes_over_arrays():
  assert validation.real_scalar('a', 0.5) == 0.5
  assert validation.real_scalar('a', math.inf) == math.inf
  assert validation.real_scalar('a', 3) == 3.0 and type(validation.real_scalar('a', 3)) is float
  assert validation.real_scalar('a', np.float32(0.25)) == 0.25
  assert validation.real_scalar('a', [1.0, 2.0]) is None
  assert validation.real_scalar('a', True) is None
  assert validation.real_scalar('a', '1') is None
  for nan in (math.nan, np.float32(math.nan)):
    error = _refusal(validation.real_scalar, 'a', nan)
    assert str(error) == ('a must be a real number or an array of real numbers without NaN,'
                          f' got {nan!r}')


def test_real_array_takes_real_arrays_and_names_what_it_refuses():
  array = validation.real_array('a', [1, 2, math.inf])
  assert array.dtype == np.float64
  np.testing.assert_array_equal(array, [1.0, 2.0, math.inf])
  np.testing.assert_array_equal(validation.real_array('a', np.array([1, 2], np.uint8)), [1, 2])
  assert str(_refusal(validation.real_array, 'a', [[1.0], [1.0, 2.0]])).startswith(
      'a must be a real number or an array of real numbers without NaN, got [[1.0], [1.0, 2.0]]')
  error = _refusal(validation.real_array, 'a', ['x'])
  assert str(error) == (
      "a must be a real number or an array of real numbers without NaN, got ['x'] (dtype <U1)")
  assert error.value == ['x']
  assert str(_refusal(validation.real_array, 'a', [True, False])).endswith('(dtype bool)')
  assert str(_refusal(validation.real_array, 'a', [1j])).endswith('(dtype complex128)')
  assert str(_refusal(validation.real_array, 'a', np.full((2, 3), math.nan))) == (
      'a must be a real number or an array of real numbers without NaN, got 6 NaN value(s) in'
      ' an array of shape (2, 3)')
  error = _refusal(validation.real_array, 'a', [0.0, math.nan])
  assert str(error).endswith('got 1 NaN value(s) in an array of shape (2,)')
  assert error.value[0] == 0.0 and math.isnan(error.value[1])


def test_real_array_does_not_copy_an_array_already_of_float64():
  given = np.array([0.5, 1.5])
  assert validation.real_array('a', given) is given
  assert validation.real_array('a', given.astype(np.float32)) is not given


def test_boolean_takes_bools_only():
  assert validation.boolean('b', True) is True
  assert validation.boolean('b', np.bool_(False)) is False
  for value in (1, 0, 1.0, 'yes', None):
    assert str(_refusal(validation.boolean, 'b', value)) == (
        f'b must be True or False, got {value!r}')


# Vectors

def test_vector_takes_sized_real_sequences_within_bounds():
  np.testing.assert_array_equal(validation.vector('v', [0, 1, 2], 3), [0.0, 1.0, 2.0])
  np.testing.assert_array_equal(validation.vector('v', np.arange(3), 3, 0.0, 2.0), [0, 1, 2])
  np.testing.assert_array_equal(validation.vector('v', (0.5,) * 5, None), [0.5] * 5)
  np.testing.assert_array_equal(validation.vector('v', [-1.0, 1.0], 2, -1.0, 1.0), [-1, 1])
  np.testing.assert_array_equal(
      validation.vector('v', [0.0, 5.0], 2, low=[0.0, 4.0], high=[1.0, 5.0]), [0, 5])


@pytest.mark.parametrize('value', [
    [0.0, 1.0], [0.0, 1.0, 2.0, 3.0], 'abc', b'abc', {'a': 1, 'b': 2, 'c': 3},
    [[0.0, 1.0, 2.0]], [0.0, [1.0], 2.0], [0.0, True, 2.0], [0.0, 1j, 2.0], [0.0, '1', 2.0],
    [0.0, math.inf, 2.0], [0.0, math.nan, 2.0], np.array([0, 1, 2], bool), 1.0,
    [0.0, 10**400, 2.0],
])
def test_vector_refuses_what_is_not_three_finite_reals(value):
  error = _refusal(validation.vector, 'v', value, 3)
  assert str(error) == f'v must be 3 finite real numbers, got {validation.shown(value)}'
  assert error.value is value


def test_vector_of_any_size_states_so():
  error = _refusal(validation.vector, 'v', 1.0, None)
  assert str(error) == 'v must be a 1-D sequence of finite real numbers, got 1.0'
  assert error.value == 1.0
  assert str(_refusal(validation.vector, 'v', [[1.0]], None)) == (
      'v must be a 1-D sequence of finite real numbers, got [[1.0]]')
  assert str(_refusal(validation.vector, 'v', [1.0, 'a'], None)).startswith(
      'v must be a 1-D sequence of finite real numbers')


@pytest.mark.parametrize('value, low, high, text', [
    ([1.5, 0.0], 0.0, 1.0, 'v must lie within [0, 1], [0, 1] per entry, got [1.5, 0.0]'),
    ([0.0, -0.5], 0.0, 1.0, 'v must lie within [0, 1], [0, 1] per entry, got [0.0, -0.5]'),
    ([0.5, 4.5], [0.0, 5.0], [1.0, 6.0],
     'v must lie within [0, 1], [5, 6] per entry, got [0.5, 4.5]'),
    ([2.0, -9.0], None, 1.0, 'v must lie within [-inf, 1], [-inf, 1] per entry, got [2.0, -9.0]'),
    ([2.0, 0.0], 0.0, None, None),
])
def test_vector_states_each_entrys_bounds(value, low, high, text):
  if text is None:
    np.testing.assert_array_equal(validation.vector('v', value, 2, low, high), value)
  else:
    assert str(_refusal(validation.vector, 'v', value, 2, low, high)) == text


def test_vector_bounds_just_inside_and_just_outside():
  validation.vector('v', [1.0, 0.0], 2, 0.0, 1.0)
  with pytest.raises(errors.InvalidParameterError):
    validation.vector('v', [1.0 + 1e-12, 0.0], 2, 0.0, 1.0)
  with pytest.raises(errors.InvalidParameterError):
    validation.vector('v', [0.5, -1e-12], 2, 0.0, 1.0)


# Choices, keywords, paths

def test_choice_lists_what_is_allowed():
  assert validation.choice('grasp', 'weld', ('weld', 'friction')) == 'weld'
  assert str(_refusal(validation.choice, 'grasp', 'glue', ('weld', 'friction'))) == (
      "grasp must be one of 'weld', 'friction', got 'glue'")
  assert str(_refusal(validation.choice, 'grasp', 1, ('weld',))) == (
      "grasp must be one of 'weld', got 1")
  assert str(_refusal(validation.choice, 'grasp', ['weld'], ('weld',))) == (
      "grasp must be one of 'weld', got ['weld']")


def test_keyword_dict_copies_and_refuses_what_is_no_keyword_dict():
  given = {'kp': 1}
  copy = validation.keyword_dict('task_kwargs', given)
  assert copy == given and copy is not given
  assert validation.keyword_dict('task_kwargs', None) == {}
  assert str(_refusal(validation.keyword_dict, 'task_kwargs', [('kp', 1)])) == (
      "task_kwargs must be None or a dict of keyword arguments (parameter name -> value), got"
      " [('kp', 1)]")
  given = {'kp': 1, 2: 3}
  error = _refusal(validation.keyword_dict, 'task_kwargs', given)
  assert str(error) == 'task_kwargs must have parameter names (str) as keys, got the key 2'
  assert error.value is given


def test_keywords_names_each_unknown_one_and_those_taken():
  validation.keywords("task 'reach'", {'tolerance': 1}, ('tolerance', 'random'))
  with pytest.raises(errors.UnknownParameterError) as refused:
    validation.keywords("task 'reach'", {'zeta': 1, 'alpha': 2, 'random': 3},
                        ('tolerance', 'random'))
  assert str(refused.value) == ("task 'reach' has no parameter 'alpha', 'zeta'; valid"
                                " parameters: tolerance, random")


def test_known_keywords_refuses_by_name_and_keeps_the_signature():

  @validation.known_keywords('the function f')
  def f(a, b=2):
    """F's doc."""
    return a + b

  assert f(1) == 3 and f(1, b=3) == 4 and f(a=1, b=1) == 2
  assert f.__doc__ == "F's doc." and f.__name__ == 'f'
  assert list(__import__('inspect').signature(f).parameters) == ['a', 'b']
  with pytest.raises(errors.UnknownParameterError,
                     match=r"^the function f has no parameter 'c'; valid parameters: a, b$"):
    f(1, c=3)


def test_path_takes_str_bytes_and_path_like():
  for value in ('out.jsonl', b'out.jsonl', pathlib.Path('out.jsonl')):
    assert validation.path('out', value) is value
  assert str(_refusal(validation.path, 'out', 3)) == (
      'out must be a path (str, bytes or os.PathLike), got 3')


# Durations: whole control steps

def test_duration_takes_whole_steps_and_names_the_nearest_when_not():
  assert validation.duration('dwell', 0.04, 0.02, 10.0) == 0.04
  assert validation.duration('dwell', 0.02, 0.02, 10.0) == 0.02
  assert validation.duration('dwell', 10.0, 0.02, 10.0) == 10.0
  assert validation.duration('dwell', 0.0600000001, 0.02, 10.0) == 0.0600000001
  assert str(_refusal(validation.duration, 'dwell', 0.05, 0.02, 10.0)) == (
      'dwell must be a whole number of 0.02 s control steps (for example 0.04 or 0.06), got'
      ' 0.05')
  assert str(_refusal(validation.duration, 'dwell', 0.0601, 0.02, 10.0)) == (
      'dwell must be a whole number of 0.02 s control steps (for example 0.06 or 0.08), got'
      ' 0.0601')


def test_duration_allows_a_millionth_of_a_step_off_a_whole_number_and_no_more():
  assert validation.duration('d', 1e-6, 1.0, 10.0, allow_zero=True) == 1e-6
  with pytest.raises(errors.InvalidParameterError, match='whole number of 1 s control steps'):
    validation.duration('d', 1.1e-6, 1.0, 10.0, allow_zero=True)


def test_duration_is_at_least_one_step_unless_zero_is_allowed():
  assert str(_refusal(validation.duration, 'dwell', 0.0, 0.02, 10.0)) == (
      'dwell must be a finite number in [0.02, 10], got 0.0')
  assert validation.duration('dwell', 0.0, 0.02, 10.0, allow_zero=True) == 0.0
  assert str(_refusal(validation.duration, 'dwell', 0.01, 0.02, 10.0, allow_zero=True)) == (
      'dwell must be a whole number of 0.02 s control steps (for example 0 or 0.02), got 0.01')
  assert str(_refusal(validation.duration, 'dwell', 10.02, 0.02, 10.0)) == (
      'dwell must be a finite number in [0.02, 10], got 10.02')


def test_duration_names_only_nearest_durations_that_are_allowed():
  assert str(_refusal(validation.duration, 'time_limit', 9.99, 0.02, 10.0)) == (
      'time_limit must be a whole number of 0.02 s control steps (for example 9.98 or 10), got'
      ' 9.99')
  assert str(_refusal(validation.duration, 'time_limit', 9.99, 0.02, 9.995)) == (
      'time_limit must be a whole number of 0.02 s control steps (for example 9.98), got 9.99')
