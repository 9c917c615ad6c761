"""The argument checks every layer uses: what each accepts, and the error that names the rest."""

import math

import hypothesis
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import validation


@hypothesis.given(st.integers(-10, 10), st.integers(-10, 10), st.integers(-10, 10))
def test_integer_takes_exactly_the_integers_within_its_bounds(value, low, high):
  if low <= value <= high:
    assert validation.integer('n', np.int64(value), low, high) == value
  else:
    with pytest.raises(errors.InvalidParameterError,
                       match=rf'^n must be an integer >= {low} and at most {high}, got'):
      validation.integer('n', value, low, high)


@pytest.mark.parametrize('value', [True, np.bool_(False), 2.0, '2', None, 2 + 0j])
def test_integer_refuses_what_is_not_an_integer_even_when_it_equals_one(value):
  with pytest.raises(errors.InvalidParameterError, match='^count must be an integer >= 0'):
    validation.integer('count', value, 0)


def test_an_error_names_the_parameter_and_keeps_the_value():
  with pytest.raises(errors.InvalidParameterError) as refused:
    validation.number_in_range('v_max', 3.0, 0.01, 2.0)
  assert refused.value.parameter == 'v_max' and refused.value.value == 3.0
  assert str(refused.value).startswith('v_max ') and 'got 3.0' in str(refused.value)


def test_renamed_gives_a_check_the_users_name():
  with pytest.raises(errors.InvalidParameterError, match=r'^object_half ') as refused:
    with validation.renamed('object_half'):
      validation.positive('resize_object half_size', -1.0)
  assert refused.value.parameter == 'object_half'


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf])
def test_positive_refuses_what_is_not_a_finite_number(value):
  with pytest.raises(errors.InvalidParameterError, match='^kp '):
    validation.positive('kp', value)


def test_vector_checks_its_length_and_each_bound():
  np.testing.assert_array_equal(validation.vector('xyz', (0.1, 0.2, 0.3), 3, 0.0, 1.0),
                                [0.1, 0.2, 0.3])
  for bad in [(0.1, 0.2), (0.1, 0.2, 1.5), (0.1, math.nan, 0.3), 'abc']:
    with pytest.raises(errors.InvalidParameterError, match='^xyz '):
      validation.vector('xyz', bad, 3, 0.0, 1.0)
