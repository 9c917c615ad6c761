"""Tests of cx4_suite.profiles: the trapezoid's reference numbers and properties, the
blends smoothstep and quintic_interpolation, and their argument checks."""

import math
import re

from hypothesis import assume
from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import profiles
from cx4_suite import trajectory

from profile_cases import acceleration_limits
from profile_cases import distances
from profile_cases import grid
from profile_cases import normalised_times
from profile_cases import positive_distances
from profile_cases import PROPERTY_SETTINGS
from profile_cases import REFERENCE_A_MAX
from profile_cases import REFERENCE_V_MAX
from profile_cases import speed_limits

# Any RuntimeWarning (0/0, inf * 0, overflow) inside the module is a bug.
pytestmark = pytest.mark.filterwarnings('error')


def _is_near_triangle_boundary(distance, v_max, a_max):
  """Whether `distance` is within a relative 1e-9 of the trapezoid/triangle boundary."""
  return math.isclose(distance, v_max * v_max / a_max, rel_tol=1e-9)


# Reference numbers.


@pytest.mark.parametrize('distance, duration, is_triangle', [
    (0.30, 1.867, False),
    (0.10, 0.756, False),
    (0.03, 0.365, True),
])
def test_reference_durations_and_kinds(distance, duration, is_triangle):
  profile = profiles.trapezoid_profile(distance, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert round(profile.duration, 3) == duration
  assert profile.is_triangle is is_triangle


def test_reference_trapezoid_fields():
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.t_acc == pytest.approx(0.2)
  assert profile.t_cruise == pytest.approx((0.30 - 0.036) / 0.18)
  assert profile.v_peak == REFERENCE_V_MAX
  assert profile.duration == pytest.approx(2 * profile.t_acc + profile.t_cruise)


def test_reference_triangle_fields():
  profile = profiles.trapezoid_profile(0.03, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.t_cruise == 0.0
  assert profile.t_acc == pytest.approx(math.sqrt(0.03 / 0.9))
  assert profile.v_peak == pytest.approx(math.sqrt(0.03 * 0.9))
  assert profile.v_peak < REFERENCE_V_MAX


def test_reference_fraction_table():
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  times = np.linspace(0.0, profile.duration, 11)
  fraction, _, _ = profile.sample(times)
  expected = [0.0000, 0.0523, 0.1640, 0.2760, 0.3880, 0.5000,
              0.6120, 0.7240, 0.8360, 0.9477, 1.0000]
  np.testing.assert_array_equal(np.round(fraction, 4), expected)
  scalar_fractions = [round(profile.sample(t)[0], 4) for t in times]
  assert scalar_fractions == expected


# Trapezoid properties.


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits)
def test_duration_matches_closed_form(distance, v_max, a_max):
  assume(not _is_near_triangle_boundary(distance, v_max, a_max))
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  if distance >= v_max * v_max / a_max:
    assert not profile.is_triangle
    assert profile.duration == pytest.approx(v_max / a_max + distance / v_max, rel=1e-12)
    assert profile.v_peak == v_max
  else:
    assert profile.is_triangle
    assert profile.duration == pytest.approx(2.0 * math.sqrt(distance / a_max), rel=1e-12)
    assert profile.v_peak == pytest.approx(math.sqrt(distance * a_max), rel=1e-12)
  assert profile.duration == pytest.approx(2.0 * profile.t_acc + profile.t_cruise, rel=1e-12)
  assert profile.t_cruise >= 0.0


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_fraction_rises_monotonically_from_zero_to_one(distance, v_max, a_max):
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  fraction, _, _ = profile.sample(grid(profile.duration))
  assert np.all(np.diff(fraction) >= -1e-12)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert profile.sample(0.0)[0] == 0.0
  assert profile.sample(profile.duration)[0] == 1.0


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits, normalised_times)
def test_velocity_and_acceleration_stay_within_limits(distance, v_max, a_max, normalised):
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  times = np.concatenate([grid(profile.duration), np.multiply(normalised, profile.duration)])
  _, velocity, acceleration = profile.sample(times)
  assert np.all(velocity >= 0.0)
  assert np.all(velocity <= v_max + 1e-12)
  assert np.all(velocity <= profile.v_peak + 1e-12)
  assert np.all(np.abs(acceleration) <= a_max + 1e-12)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_velocity_is_zero_at_both_ends(distance, v_max, a_max):
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  almost_done = profile.duration * (1.0 - 1e-9)
  for t in (-1.0, 0.0, profile.duration, profile.duration + 1.0):
    assert profile.sample(t)[1] == 0.0
  assert profile.sample(almost_done)[1] <= (
      a_max * profile.duration * 1e-9 + 1e-12)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_integral_of_velocity_is_distance_travelled(distance, v_max, a_max):
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  times = np.linspace(0.0, profile.duration, 4001)
  step = times[1] - times[0]
  fraction, velocity, _ = profile.sample(times)
  travelled = np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1]) * step)])
  # The trapezoid rule is exact on linear pieces; only the cells with a kink err.
  tolerance = a_max * step * step + 1e-10 * distance
  np.testing.assert_allclose(travelled, distance * fraction, rtol=0.0, atol=tolerance)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_velocity_and_acceleration_are_derivatives(distance, v_max, a_max):
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  h = profile.duration * 1e-6
  times = np.linspace(2 * h, profile.duration - 2 * h, 501)
  fraction_after, velocity_after, _ = profile.sample(times + h)
  fraction_before, velocity_before, _ = profile.sample(times - h)
  _, velocity, acceleration = profile.sample(times)
  numeric_velocity = distance * (fraction_after - fraction_before) / (2 * h)
  np.testing.assert_allclose(numeric_velocity, velocity, rtol=0.0,
                             atol=a_max * h + 1e-7 * profile.v_peak)
  boundaries = np.array([profile.t_acc, profile.t_acc + profile.t_cruise])
  away_from_kinks = np.min(np.abs(times[:, None] - boundaries), axis=1) > 2 * h
  numeric_acceleration = (velocity_after - velocity_before) / (2 * h)
  np.testing.assert_allclose(numeric_acceleration[away_from_kinks],
                             acceleration[away_from_kinks], rtol=0.0, atol=1e-5 * a_max)


@PROPERTY_SETTINGS
@given(speed_limits, acceleration_limits)
def test_profile_is_continuous_across_triangle_boundary(v_max, a_max):
  boundary = v_max * v_max / a_max
  triangle = profiles.trapezoid_profile(boundary * (1.0 - 1e-9), v_max, a_max)
  trapezoid = profiles.trapezoid_profile(boundary * (1.0 + 1e-9), v_max, a_max)
  assert triangle.is_triangle
  assert not trapezoid.is_triangle
  assert triangle.duration == pytest.approx(trapezoid.duration, rel=1e-6)
  assert triangle.v_peak == pytest.approx(trapezoid.v_peak, rel=1e-6)
  times = grid(trapezoid.duration, n_points=501)
  # Acceleration jumps at the phase ends in both kinds, so only fraction and velocity compare.
  triangle_fraction, triangle_velocity, _ = triangle.sample(times)
  trapezoid_fraction, trapezoid_velocity, _ = trapezoid.sample(times)
  np.testing.assert_allclose(triangle_fraction, trapezoid_fraction, rtol=0.0, atol=1e-6)
  np.testing.assert_allclose(triangle_velocity, trapezoid_velocity, rtol=0.0, atol=1e-6 * v_max)


def test_phase_boundaries_belong_to_the_later_phase():
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  cruise_end = profile.t_acc + profile.t_cruise
  assert profile.sample(0.0)[2] == REFERENCE_A_MAX
  assert profile.sample(profile.t_acc)[2] == 0.0
  assert profile.sample(cruise_end)[2] == -REFERENCE_A_MAX
  assert profile.sample(profile.duration) == (1.0, 0.0, 0.0)
  assert profile.sample(np.nextafter(0.0, -1.0)) == (0.0, 0.0, 0.0)


def test_triangle_peaks_at_its_midpoint():
  profile = profiles.trapezoid_profile(0.03, REFERENCE_V_MAX, REFERENCE_A_MAX)
  fraction, velocity, acceleration = profile.sample(profile.t_acc)
  assert fraction == pytest.approx(0.5)
  assert velocity == pytest.approx(profile.v_peak)
  assert acceleration == -REFERENCE_A_MAX


def test_zero_distance_is_finished_at_once():
  profile = profiles.trapezoid_profile(0.0, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.duration == 0.0
  fraction, velocity, acceleration = profile.sample([-1.0, 0.0, 0.5, 10.0])
  np.testing.assert_array_equal(fraction, [0.0, 1.0, 1.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert profile.sample(0.0) == (1.0, 0.0, 0.0)


def test_infinite_times_are_before_start_and_after_end():
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  fraction, velocity, acceleration = profile.sample([-np.inf, np.inf])
  np.testing.assert_array_equal(fraction, [0.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)


# Smoothstep.


@pytest.mark.parametrize('x, expected', [
    (-1.0, 0.0), (0.0, 0.0), (0.25, 0.15625), (0.5, 0.5), (0.75, 0.84375), (1.0, 1.0),
    (2, 1.0), (-np.inf, 0.0), (np.inf, 1.0),
])
def test_smoothstep_values(x, expected):
  value = profiles.smoothstep(x)
  assert type(value) is float
  assert value == expected


def test_smoothstep_keeps_array_shape():
  x = np.array([[-1.0, 0.25], [0.75, 3.0]])
  np.testing.assert_array_equal(profiles.smoothstep(x), [[0.0, 0.15625], [0.84375, 1.0]])


# Quintic interpolation.


@st.composite
def joint_segments(draw):
  """Draws (q0, qf, n_points) with independent start and end configurations."""
  n_joints = draw(st.integers(1, 6))
  joint_values = st.lists(st.floats(-10.0, 10.0), min_size=n_joints, max_size=n_joints)
  return np.array(draw(joint_values)), np.array(draw(joint_values)), draw(st.integers(2, 200))


@PROPERTY_SETTINGS
@given(joint_segments())
def test_quintic_interpolation_runs_from_start_to_end(segment):
  q0, qf, n_points = segment
  path = profiles.quintic_interpolation(q0, qf, n_points)
  assert path.shape == (n_points, len(q0))
  np.testing.assert_array_equal(path[0], q0)
  np.testing.assert_array_equal(path[-1], qf)
  steps = np.diff(path, axis=0)
  rising = qf > q0
  assert np.all(steps[:, rising] >= 0.0)
  assert np.all(steps[:, ~rising] <= 0.0)
  s = np.linspace(0.0, 1.0, n_points)[:, None]
  expected = q0 + (qf - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
  np.testing.assert_allclose(path, expected, rtol=0.0, atol=1e-12)


def test_quintic_interpolation_ends_exactly_where_plain_lerp_would_round():
  q0, qf = np.array([-2.5]), np.array([0.7])
  assert q0 + (qf - q0) != qf
  np.testing.assert_array_equal(profiles.quintic_interpolation(q0, qf, 7)[-1], qf)


def test_quintic_interpolation_reference_rows():
  path = profiles.quintic_interpolation([0.0, 1.0], [1.0, -1.0], 5)
  np.testing.assert_allclose(path[:, 0], [0.0, 0.103515625, 0.5, 0.896484375, 1.0])
  np.testing.assert_allclose(path[:, 1], [1.0, 0.79296875, 0.0, -0.79296875, -1.0])


# Scalar and array paths.


@pytest.mark.parametrize('t', [np.float64(0.4), np.float32(0.4), np.int64(1), 1])
def test_numpy_and_integer_scalars_give_python_floats(t):
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  values = profile.sample(t)
  assert all(type(value) is float for value in values)
  assert values == profile.sample(float(t))


@pytest.mark.parametrize('shape', [(), (0,), (3,), (2, 3)])
def test_outputs_have_the_shape_of_t(shape):
  times = np.full(shape, 0.4)
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert [np.shape(value) for value in profile.sample(times)] == [shape] * 3
  assert np.shape(profiles.smoothstep(times)) == shape


# Argument checks.

_PROFILE = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)


@pytest.mark.parametrize('call, message', [
    (lambda: profiles.trapezoid_profile(-0.1, 0.18, 0.9), 'distance must be'),
    (lambda: profiles.trapezoid_profile(math.inf, 0.18, 0.9), 'distance must be'),
    (lambda: profiles.trapezoid_profile(math.nan, 0.18, 0.9), 'distance must be'),
    (lambda: profiles.trapezoid_profile(True, 0.18, 0.9), 'distance must be'),
    (lambda: profiles.trapezoid_profile('0.3', 0.18, 0.9), 'distance must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.0, 0.9), 'v_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, -1.0, 0.9), 'v_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, math.inf, 0.9), 'v_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, math.nan, 0.9), 'v_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, True, 0.9), 'v_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.18, 0.0), 'a_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.18, -0.9), 'a_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.18, math.inf), 'a_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.18, math.nan), 'a_max must be'),
    (lambda: profiles.trapezoid_profile(0.3, 0.18, False), 'a_max must be'),
    (lambda: _PROFILE.sample(math.nan), 't must be'),
    (lambda: _PROFILE.sample([0.1, math.nan]), 't must be'),
    (lambda: _PROFILE.sample(True), 't must be'),
    (lambda: _PROFILE.sample(['a']), 't must be'),
    (lambda: _PROFILE.sample([1.0, 1j]), 't must be'),
    (lambda: profiles.smoothstep(math.nan), 'x must be'),
    (lambda: profiles.smoothstep([0.5, math.nan]), 'x must be'),
    (lambda: profiles.smoothstep(False), 'x must be'),
    (lambda: profiles.quintic_interpolation([0.0], [1.0], 1), 'n_points must be'),
    (lambda: profiles.quintic_interpolation([0.0], [1.0], 0), 'n_points must be'),
    (lambda: profiles.quintic_interpolation([0.0], [1.0], 5.0), 'n_points must be'),
    (lambda: profiles.quintic_interpolation([0.0], [1.0], True), 'n_points must be'),
    (lambda: profiles.quintic_interpolation([0.0, 1.0], [1.0], 5), 'q0 and qf must'),
    (lambda: profiles.quintic_interpolation([0.0, math.nan], [1.0, 1.0], 5), 'q0 must be'),
    (lambda: profiles.quintic_interpolation([0.0, 1.0], [1.0, math.inf], 5), 'qf must be'),
    (lambda: profiles.quintic_interpolation([[0.0, 1.0]], [[1.0, 1.0]], 5), 'q0 must be'),
    (lambda: profiles.quintic_interpolation([True, False], [1.0, 1.0], 5), 'q0 must be'),
])
def test_bad_arguments_raise_value_error_naming_them(call, message):
  with pytest.raises(ValueError, match=re.escape(message)):
    call()


@pytest.mark.parametrize('call, message', [
    (lambda: profiles.trapezoid_profile(0.3, -1.0, 0.9),
     'v_max must be a finite number > 0, got -1.0'),
    (lambda: profiles.trapezoid_profile(-0.5, 0.18, 0.9),
     'distance must be a finite number >= 0, got -0.5'),
    (lambda: profiles.quintic_interpolation([0.0], [1.0], 1),
     'n_points must be an integer >= 2, got 1'),
])
def test_error_messages_give_value_and_allowed_range(call, message):
  with pytest.raises(ValueError, match=f'^{re.escape(message)}$'):
    call()


# What mutation found unpinned.


@pytest.mark.parametrize('name', ['step', 'linear', 'trapezoid', 'quintic', 'smoothstep',
                                  'scurve'])
@pytest.mark.parametrize('t', [math.nan, [0.1, math.nan]])
def test_every_profiles_sample_names_a_bad_t(name, t):
  profile = trajectory.make_profile(name, 0.3, REFERENCE_V_MAX, REFERENCE_A_MAX, 5.0)
  with pytest.raises(ValueError, match='^t must be a real number'):
    profile.sample(t)


def test_smoothsteps_array_path_gives_the_scalar_paths_floats():
  x = np.linspace(0.001, 0.999, 999)
  np.testing.assert_array_equal(profiles.smoothstep(x), [profiles.smoothstep(v) for v in x])


def test_a_zero_distance_stretched_to_a_duration_is_a_triangle_of_no_speed():
  profile = trajectory.make_profile('trapezoid', 0.0, REFERENCE_V_MAX, REFERENCE_A_MAX, 5.0,
                                    duration=2.0)
  assert profile == profiles.TrapezoidProfile(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0)
  assert profile.is_triangle
  assert profile.sample(0.5) == (0.125, 0.0, 0.0)  # 2 u^2 of its normalised time, u = 1/4


def test_a_triangle_keeps_the_speed_limit_it_is_the_shortest_for():
  profile = trajectory.make_profile('trapezoid', 0.01, 0.5, 0.5, 1.0)
  assert profile.is_triangle and profile.v_max == 0.5
  assert profile.v_peak == pytest.approx(math.sqrt(0.01 * 0.5), abs=1e-15)
