"""Tests of cx4_suite.trajectory: reference numbers, profile properties and argument checks."""

import copy
import inspect
import math
import pickle
import re

from hypothesis import assume
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import trajectory

# Any RuntimeWarning (0/0, inf * 0, overflow) inside the module is a bug.
pytestmark = pytest.mark.filterwarnings('error')

PROPERTY_SETTINGS = settings(max_examples=150, deadline=None, derandomize=True)

# Reference limits, m/s and m/s^2.
REFERENCE_V_MAX = 0.18
REFERENCE_A_MAX = 0.9

distances = st.floats(0.0, 2.0)
positive_distances = st.floats(1e-6, 2.0)
speed_limits = st.floats(0.01, 2.0)
acceleration_limits = st.floats(0.05, 20.0)
durations = st.floats(1e-3, 100.0)
normalised_times = st.lists(st.floats(-0.5, 1.5), min_size=1, max_size=50)

BLEND_SAMPLES = [
    pytest.param(trajectory.quintic_sample, id='quintic'),
    pytest.param(trajectory.smoothstep_sample, id='smoothstep'),
]


def _grid(duration, n_points=2001, margin=0.1):
  """Evenly spaced times covering the segment plus a margin either side, s."""
  return np.linspace(-margin * duration, (1.0 + margin) * duration, n_points)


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
  profile = trajectory.trapezoid_profile(distance, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert round(profile.duration, 3) == duration
  assert profile.is_triangle is is_triangle


def test_reference_trapezoid_fields():
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.t_acc == pytest.approx(0.2)
  assert profile.t_cruise == pytest.approx((0.30 - 0.036) / 0.18)
  assert profile.v_peak == REFERENCE_V_MAX
  assert profile.duration == pytest.approx(2 * profile.t_acc + profile.t_cruise)


def test_reference_triangle_fields():
  profile = trajectory.trapezoid_profile(0.03, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.t_cruise == 0.0
  assert profile.t_acc == pytest.approx(math.sqrt(0.03 / 0.9))
  assert profile.v_peak == pytest.approx(math.sqrt(0.03 * 0.9))
  assert profile.v_peak < REFERENCE_V_MAX


def test_reference_fraction_table():
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  times = np.linspace(0.0, profile.duration, 11)
  fraction, _, _ = trajectory.trapezoid_sample(profile, times)
  expected = [0.0000, 0.0523, 0.1640, 0.2760, 0.3880, 0.5000,
              0.6120, 0.7240, 0.8360, 0.9477, 1.0000]
  np.testing.assert_array_equal(np.round(fraction, 4), expected)
  scalar_fractions = [round(trajectory.trapezoid_sample(profile, t)[0], 4) for t in times]
  assert scalar_fractions == expected


# Trapezoid properties.


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits)
def test_duration_matches_closed_form(distance, v_max, a_max):
  assume(not _is_near_triangle_boundary(distance, v_max, a_max))
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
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
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  fraction, _, _ = trajectory.trapezoid_sample(profile, _grid(profile.duration))
  assert np.all(np.diff(fraction) >= -1e-12)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert trajectory.trapezoid_sample(profile, 0.0)[0] == 0.0
  assert trajectory.trapezoid_sample(profile, profile.duration)[0] == 1.0


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits, normalised_times)
def test_velocity_and_acceleration_stay_within_limits(distance, v_max, a_max, normalised):
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  times = np.concatenate([_grid(profile.duration), np.multiply(normalised, profile.duration)])
  _, velocity, acceleration = trajectory.trapezoid_sample(profile, times)
  assert np.all(velocity >= 0.0)
  assert np.all(velocity <= v_max + 1e-12)
  assert np.all(velocity <= profile.v_peak + 1e-12)
  assert np.all(np.abs(acceleration) <= a_max + 1e-12)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_velocity_is_zero_at_both_ends(distance, v_max, a_max):
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  almost_done = profile.duration * (1.0 - 1e-9)
  for t in (-1.0, 0.0, profile.duration, profile.duration + 1.0):
    assert trajectory.trapezoid_sample(profile, t)[1] == 0.0
  assert trajectory.trapezoid_sample(profile, almost_done)[1] <= (
      a_max * profile.duration * 1e-9 + 1e-12)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_integral_of_velocity_is_distance_travelled(distance, v_max, a_max):
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  times = np.linspace(0.0, profile.duration, 4001)
  step = times[1] - times[0]
  fraction, velocity, _ = trajectory.trapezoid_sample(profile, times)
  travelled = np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1]) * step)])
  # The trapezoid rule is exact on linear pieces; only the cells with a kink err.
  tolerance = a_max * step * step + 1e-10 * distance
  np.testing.assert_allclose(travelled, distance * fraction, rtol=0.0, atol=tolerance)


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits)
def test_velocity_and_acceleration_are_derivatives(distance, v_max, a_max):
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  h = profile.duration * 1e-6
  times = np.linspace(2 * h, profile.duration - 2 * h, 501)
  fraction_after, velocity_after, _ = trajectory.trapezoid_sample(profile, times + h)
  fraction_before, velocity_before, _ = trajectory.trapezoid_sample(profile, times - h)
  _, velocity, acceleration = trajectory.trapezoid_sample(profile, times)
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
  triangle = trajectory.trapezoid_profile(boundary * (1.0 - 1e-9), v_max, a_max)
  trapezoid = trajectory.trapezoid_profile(boundary * (1.0 + 1e-9), v_max, a_max)
  assert triangle.is_triangle
  assert not trapezoid.is_triangle
  assert triangle.duration == pytest.approx(trapezoid.duration, rel=1e-6)
  assert triangle.v_peak == pytest.approx(trapezoid.v_peak, rel=1e-6)
  times = _grid(trapezoid.duration, n_points=501)
  # Acceleration jumps at the phase ends in both kinds, so only fraction and velocity compare.
  triangle_fraction, triangle_velocity, _ = trajectory.trapezoid_sample(triangle, times)
  trapezoid_fraction, trapezoid_velocity, _ = trajectory.trapezoid_sample(trapezoid, times)
  np.testing.assert_allclose(triangle_fraction, trapezoid_fraction, rtol=0.0, atol=1e-6)
  np.testing.assert_allclose(triangle_velocity, trapezoid_velocity, rtol=0.0, atol=1e-6 * v_max)


def test_phase_boundaries_belong_to_the_later_phase():
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  cruise_end = profile.t_acc + profile.t_cruise
  assert trajectory.trapezoid_sample(profile, 0.0)[2] == REFERENCE_A_MAX
  assert trajectory.trapezoid_sample(profile, profile.t_acc)[2] == 0.0
  assert trajectory.trapezoid_sample(profile, cruise_end)[2] == -REFERENCE_A_MAX
  assert trajectory.trapezoid_sample(profile, profile.duration) == (1.0, 0.0, 0.0)
  assert trajectory.trapezoid_sample(profile, np.nextafter(0.0, -1.0)) == (0.0, 0.0, 0.0)


def test_triangle_peaks_at_its_midpoint():
  profile = trajectory.trapezoid_profile(0.03, REFERENCE_V_MAX, REFERENCE_A_MAX)
  fraction, velocity, acceleration = trajectory.trapezoid_sample(profile, profile.t_acc)
  assert fraction == pytest.approx(0.5)
  assert velocity == pytest.approx(profile.v_peak)
  assert acceleration == -REFERENCE_A_MAX


def test_zero_distance_is_finished_at_once():
  profile = trajectory.trapezoid_profile(0.0, REFERENCE_V_MAX, REFERENCE_A_MAX)
  assert profile.duration == 0.0
  fraction, velocity, acceleration = trajectory.trapezoid_sample(profile, [-1.0, 0.0, 0.5, 10.0])
  np.testing.assert_array_equal(fraction, [0.0, 1.0, 1.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert trajectory.trapezoid_sample(profile, 0.0) == (1.0, 0.0, 0.0)


def test_infinite_times_are_before_start_and_after_end():
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  fraction, velocity, acceleration = trajectory.trapezoid_sample(profile, [-np.inf, np.inf])
  np.testing.assert_array_equal(fraction, [0.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)


# Linear and step.


@PROPERTY_SETTINGS
@given(durations, distances, normalised_times)
def test_linear_moves_at_constant_speed(duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, velocity, acceleration = trajectory.linear_sample(times, duration, distance)
  inside = (times >= 0.0) & (times < duration)
  np.testing.assert_array_equal(fraction[inside], times[inside] / duration)
  np.testing.assert_array_equal(velocity[inside], distance / duration)
  np.testing.assert_array_equal(fraction[times < 0.0], 0.0)
  np.testing.assert_array_equal(fraction[times >= duration], 1.0)
  np.testing.assert_array_equal(velocity[~inside], 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)


def test_linear_boundaries():
  assert trajectory.linear_sample(0.0, 2.0, 0.5) == (0.0, 0.25, 0.0)
  assert trajectory.linear_sample(1.0, 2.0, 0.5) == (0.5, 0.25, 0.0)
  assert trajectory.linear_sample(2.0, 2.0, 0.5) == (1.0, 0.0, 0.0)
  assert trajectory.linear_sample(-1e-12, 2.0, 0.5) == (0.0, 0.0, 0.0)


def test_step_jumps_just_after_zero():
  times = [-np.inf, -1.0, -0.0, 0.0, 5e-324, 1.0, np.inf]
  fraction, velocity, acceleration = trajectory.step_sample(times, 0.3)
  np.testing.assert_array_equal(fraction, [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert trajectory.step_sample(0.0) == (0.0, 0.0, 0.0)
  assert trajectory.step_sample(1e-9) == (1.0, 0.0, 0.0)


# Quintic and smoothstep.


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_starts_and_ends_at_rest(sample, duration, distance):
  assert sample(0.0, duration, distance)[:2] == (0.0, 0.0)
  assert sample(duration, duration, distance) == (1.0, 0.0, 0.0)
  _, velocity, _ = sample(duration * (1.0 - 1e-9), duration, distance)
  assert 0.0 <= velocity <= 1e-8 * distance / duration


@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_quintic_acceleration_is_zero_at_both_ends(duration, distance):
  assert trajectory.quintic_sample(0.0, duration, distance)[2] == 0.0
  _, _, acceleration = trajectory.quintic_sample(duration * (1.0 - 1e-9), duration, distance)
  assert abs(acceleration) <= 1e-7 * distance / duration**2


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_fraction_is_monotone_and_bounded(sample, duration, distance):
  fraction, velocity, _ = sample(_grid(duration), duration, distance)
  assert np.all(np.diff(fraction) >= 0.0)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert np.all(velocity >= 0.0)


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances, normalised=normalised_times)
def test_blend_is_point_symmetric(sample, duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, velocity, acceleration = sample(times, duration, distance)
  mirrored_times = duration - times
  mirrored_fraction, mirrored_velocity, mirrored_acceleration = sample(
      mirrored_times, duration, distance)
  inside = ((times > 0.0) & (times < duration)
            & (mirrored_times > 0.0) & (mirrored_times < duration))
  np.testing.assert_allclose(mirrored_fraction, 1.0 - fraction, rtol=0.0, atol=1e-12)
  np.testing.assert_allclose(mirrored_velocity[inside], velocity[inside],
                             rtol=0.0, atol=1e-9 * distance / duration)
  np.testing.assert_allclose(mirrored_acceleration[inside], -acceleration[inside],
                             rtol=0.0, atol=1e-9 * distance / duration**2)


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_velocity_and_acceleration_are_derivatives(sample, duration, distance):
  h = duration * 1e-6
  times = np.linspace(2 * h, duration - 2 * h, 501)
  fraction_after, velocity_after, _ = sample(times + h, duration, distance)
  fraction_before, velocity_before, _ = sample(times - h, duration, distance)
  _, velocity, acceleration = sample(times, duration, distance)
  np.testing.assert_allclose(distance * (fraction_after - fraction_before) / (2 * h), velocity,
                             rtol=0.0, atol=1e-6 * distance / duration)
  np.testing.assert_allclose((velocity_after - velocity_before) / (2 * h), acceleration,
                             rtol=0.0, atol=1e-6 * distance / duration**2)


def test_quintic_reference_values():
  fraction, velocity, acceleration = trajectory.quintic_sample(1.0, 2.0, 0.3)
  assert fraction == 0.5
  assert velocity == pytest.approx(1.875 * 0.3 / 2.0)
  assert acceleration == pytest.approx(0.0, abs=1e-15)
  fraction, velocity, acceleration = trajectory.quintic_sample(0.5, 2.0, 0.3)
  assert fraction == pytest.approx(10 * 0.25**3 - 15 * 0.25**4 + 6 * 0.25**5)
  assert velocity == pytest.approx(0.3 / 2.0 * 30 * 0.25**2 * 0.75**2)
  assert acceleration == pytest.approx(0.3 / 4.0 * 60 * 0.25 * 0.75 * 0.5)


def test_smoothstep_sample_reference_values():
  assert trajectory.smoothstep_sample(0.0, 2.0, 0.3) == (0.0, 0.0, pytest.approx(6 * 0.3 / 4.0))
  fraction, velocity, acceleration = trajectory.smoothstep_sample(1.0, 2.0, 0.3)
  assert fraction == 0.5
  assert velocity == pytest.approx(1.5 * 0.3 / 2.0)
  assert acceleration == pytest.approx(0.0, abs=1e-15)


@PROPERTY_SETTINGS
@given(duration=durations, distance=distances, normalised=normalised_times)
def test_smoothstep_sample_fraction_is_smoothstep_of_normalised_time(
    duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, _, _ = trajectory.smoothstep_sample(times, duration, distance)
  np.testing.assert_array_equal(fraction, trajectory.smoothstep(times / duration))


@pytest.mark.parametrize('x, expected', [
    (-1.0, 0.0), (0.0, 0.0), (0.25, 0.15625), (0.5, 0.5), (0.75, 0.84375), (1.0, 1.0),
    (2, 1.0), (-np.inf, 0.0), (np.inf, 1.0),
])
def test_smoothstep_values(x, expected):
  value = trajectory.smoothstep(x)
  assert type(value) is float
  assert value == expected


def test_smoothstep_keeps_array_shape():
  x = np.array([[-1.0, 0.25], [0.75, 3.0]])
  np.testing.assert_array_equal(trajectory.smoothstep(x), [[0.0, 0.15625], [0.84375, 1.0]])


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
  path = trajectory.quintic_interpolation(q0, qf, n_points)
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
  np.testing.assert_array_equal(trajectory.quintic_interpolation(q0, qf, 7)[-1], qf)


def test_quintic_interpolation_reference_rows():
  path = trajectory.quintic_interpolation([0.0, 1.0], [1.0, -1.0], 5)
  np.testing.assert_allclose(path[:, 0], [0.0, 0.103515625, 0.5, 0.896484375, 1.0])
  np.testing.assert_allclose(path[:, 1], [1.0, 0.79296875, 0.0, -0.79296875, -1.0])


# Scalar and array paths.


def _sampler_cases(distance, v_max, a_max, duration):
  """(name, sample function of t, boundary times) for every `*_sample` function."""
  profile = trajectory.trapezoid_profile(distance, v_max, a_max)
  return [
      ('trapezoid', lambda t: trajectory.trapezoid_sample(profile, t),
       [profile.t_acc, profile.t_acc + profile.t_cruise, profile.duration]),
      ('linear', lambda t: trajectory.linear_sample(t, duration, distance), [duration]),
      ('step', lambda t: trajectory.step_sample(t, distance), []),
      ('quintic', lambda t: trajectory.quintic_sample(t, duration, distance),
       [duration / 2, duration]),
      ('smoothstep', lambda t: trajectory.smoothstep_sample(t, duration, distance),
       [duration / 2, duration]),
  ]


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits, durations, normalised_times)
def test_scalar_and_array_paths_agree_exactly(distance, v_max, a_max, duration, normalised):
  for name, sample, boundaries in _sampler_cases(distance, v_max, a_max, duration):
    times = np.concatenate([np.multiply(normalised, duration), boundaries,
                            [0.0, -0.0, -np.inf, np.inf]])
    array_values = sample(times)
    for i, t in enumerate(times):
      scalar_values = sample(float(t))
      assert all(type(value) is float for value in scalar_values), name
      assert scalar_values == tuple(values[i] for values in array_values), (name, t)


@pytest.mark.parametrize('t', [np.float64(0.4), np.float32(0.4), np.int64(1), 1])
def test_numpy_and_integer_scalars_give_python_floats(t):
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  values = trajectory.trapezoid_sample(profile, t)
  assert all(type(value) is float for value in values)
  assert values == trajectory.trapezoid_sample(profile, float(t))


@pytest.mark.parametrize('shape', [(), (0,), (3,), (2, 3)])
def test_outputs_have_the_shape_of_t(shape):
  times = np.full(shape, 0.4)
  profile = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  for values in (trajectory.trapezoid_sample(profile, times),
                 trajectory.linear_sample(times, 1.0),
                 trajectory.step_sample(times),
                 trajectory.quintic_sample(times, 1.0),
                 trajectory.smoothstep_sample(times, 1.0)):
    assert [np.shape(value) for value in values] == [shape] * 3
  assert np.shape(trajectory.smoothstep(times)) == shape


# Argument checks.

_PROFILE = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)


@pytest.mark.parametrize('call, message', [
    (lambda: trajectory.trapezoid_profile(-0.1, 0.18, 0.9), 'distance must be'),
    (lambda: trajectory.trapezoid_profile(math.inf, 0.18, 0.9), 'distance must be'),
    (lambda: trajectory.trapezoid_profile(math.nan, 0.18, 0.9), 'distance must be'),
    (lambda: trajectory.trapezoid_profile(True, 0.18, 0.9), 'distance must be'),
    (lambda: trajectory.trapezoid_profile('0.3', 0.18, 0.9), 'distance must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.0, 0.9), 'v_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, -1.0, 0.9), 'v_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, math.inf, 0.9), 'v_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, math.nan, 0.9), 'v_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, True, 0.9), 'v_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.18, 0.0), 'a_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.18, -0.9), 'a_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.18, math.inf), 'a_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.18, math.nan), 'a_max must be'),
    (lambda: trajectory.trapezoid_profile(0.3, 0.18, False), 'a_max must be'),
    (lambda: trajectory.linear_sample(0.1, 0.0), 'duration must be'),
    (lambda: trajectory.linear_sample(0.1, -1.0), 'duration must be'),
    (lambda: trajectory.linear_sample(0.1, math.inf), 'duration must be'),
    (lambda: trajectory.linear_sample(0.1, math.nan), 'duration must be'),
    (lambda: trajectory.linear_sample(0.1, True), 'duration must be'),
    (lambda: trajectory.quintic_sample(0.1, 0.0), 'duration must be'),
    (lambda: trajectory.quintic_sample(0.1, math.inf), 'duration must be'),
    (lambda: trajectory.smoothstep_sample(0.1, 0.0), 'duration must be'),
    (lambda: trajectory.smoothstep_sample(0.1, -2.0), 'duration must be'),
    (lambda: trajectory.linear_sample(0.1, 1.0, -0.3), 'distance must be'),
    (lambda: trajectory.quintic_sample(0.1, 1.0, math.nan), 'distance must be'),
    (lambda: trajectory.smoothstep_sample(0.1, 1.0, math.inf), 'distance must be'),
    (lambda: trajectory.step_sample(0.1, -0.3), 'distance must be'),
    (lambda: trajectory.trapezoid_sample(_PROFILE, math.nan), 't must be'),
    (lambda: trajectory.trapezoid_sample(_PROFILE, [0.1, math.nan]), 't must be'),
    (lambda: trajectory.trapezoid_sample(_PROFILE, True), 't must be'),
    (lambda: trajectory.trapezoid_sample(_PROFILE, ['a']), 't must be'),
    (lambda: trajectory.trapezoid_sample(_PROFILE, [1.0, 1j]), 't must be'),
    (lambda: trajectory.linear_sample(np.float32('nan'), 1.0), 't must be'),
    (lambda: trajectory.step_sample(math.nan), 't must be'),
    (lambda: trajectory.step_sample(np.array([[0.0], [math.nan]])), 't must be'),
    (lambda: trajectory.quintic_sample([math.nan], 1.0), 't must be'),
    (lambda: trajectory.smoothstep_sample(math.nan, 1.0), 't must be'),
    (lambda: trajectory.smoothstep(math.nan), 'x must be'),
    (lambda: trajectory.smoothstep([0.5, math.nan]), 'x must be'),
    (lambda: trajectory.smoothstep(False), 'x must be'),
    (lambda: trajectory.quintic_interpolation([0.0], [1.0], 1), 'n_points must be'),
    (lambda: trajectory.quintic_interpolation([0.0], [1.0], 0), 'n_points must be'),
    (lambda: trajectory.quintic_interpolation([0.0], [1.0], 5.0), 'n_points must be'),
    (lambda: trajectory.quintic_interpolation([0.0], [1.0], True), 'n_points must be'),
    (lambda: trajectory.quintic_interpolation([0.0, 1.0], [1.0], 5), 'q0 and qf must'),
    (lambda: trajectory.quintic_interpolation([0.0, math.nan], [1.0, 1.0], 5), 'q0 must be'),
    (lambda: trajectory.quintic_interpolation([0.0, 1.0], [1.0, math.inf], 5), 'qf must be'),
    (lambda: trajectory.quintic_interpolation([[0.0, 1.0]], [[1.0, 1.0]], 5), 'q0 must be'),
    (lambda: trajectory.quintic_interpolation([True, False], [1.0, 1.0], 5), 'q0 must be'),
])
def test_bad_arguments_raise_value_error_naming_them(call, message):
  with pytest.raises(ValueError, match=re.escape(message)):
    call()


@pytest.mark.parametrize('call, message', [
    (lambda: trajectory.trapezoid_profile(0.3, -1.0, 0.9),
     'v_max must be a finite number > 0, got -1.0'),
    (lambda: trajectory.trapezoid_profile(-0.5, 0.18, 0.9),
     'distance must be a finite number >= 0, got -0.5'),
    (lambda: trajectory.quintic_sample(0.1, 0.0),
     'duration must be a finite number > 0, got 0.0'),
    (lambda: trajectory.quintic_interpolation([0.0], [1.0], 1),
     'n_points must be an integer >= 2, got 1'),
])
def test_error_messages_give_value_and_allowed_range(call, message):
  with pytest.raises(ValueError, match=f'^{re.escape(message)}$'):
    call()


# Profile objects and the registry.

PROFILE_NAMES = list(trajectory.PROFILES)
STRETCHABLE_NAMES = [name for name in PROFILE_NAMES if name != 'step']
# How many of (v_max, a_max, j_max), in that order, each shape keeps to.
RESPECTED_LIMIT_COUNT = {
    'step': 0, 'linear': 1, 'trapezoid': 2, 'smoothstep': 2, 'quintic': 3, 'scurve': 3,
}
PEAK_TOLERANCE = 1e-9  # relative
# A distance, m, and limits, m/s, m/s^2 and m/s^3, of a typical segment.
REFERENCE_SEGMENT = (0.30, REFERENCE_V_MAX, REFERENCE_A_MAX, 10.0)

jerk_limits = st.floats(0.1, 500.0)
stretches = st.floats(1.0, 20.0)
# Distances, m, of profile objects: none so small that their accelerations overflow.
profile_distances = st.one_of(st.just(0.0), st.floats(1e-12, 2.0))


@st.composite
def profile_cases(draw, name, distance=profile_distances):
  """Draws (profile, (v_max, a_max, j_max)): the shortest profile, or one stretched longer."""
  length = draw(distance)
  limits = (draw(speed_limits), draw(acceleration_limits), draw(jerk_limits))
  shortest = trajectory.make_profile(name, length, *limits)
  if name == 'step' or not draw(st.booleans()):
    return shortest, limits
  duration = draw(durations) if length == 0.0 else shortest.duration * draw(stretches)
  return trajectory.make_profile(name, length, *limits, duration=duration), limits


def _times_around(profile, n_points=2001):
  """Times covering the profile's span and a margin either side, and its phase boundaries, s."""
  if profile.duration == 0.0:
    return np.array([-1.0, -1e-9, 0.0, 1e-9, 1.0])
  return np.sort(np.concatenate([_grid(profile.duration, n_points), [0.0, profile.duration],
                                 _phase_boundaries(profile)]))


def _phase_boundaries(profile):
  """The times, s, where the profile's phases meet."""
  if isinstance(profile, trajectory.TrapezoidProfile):
    return [profile.t_acc, profile.t_acc + profile.t_cruise]
  if isinstance(profile, trajectory.SCurveProfile):
    lengths = [profile.t_jerk, profile.t_accel, profile.t_jerk, profile.t_cruise,
               profile.t_jerk, profile.t_accel]
    return list(np.cumsum(lengths))
  return [profile.duration / 2]


def _peaks(profile):
  return profile.peak_velocity, profile.peak_acceleration, profile.peak_jerk


def test_registry_names_and_signature():
  assert PROFILE_NAMES == ['step', 'linear', 'trapezoid', 'quintic', 'smoothstep', 'scurve']
  for name, constructor in trajectory.PROFILES.items():
    parameters = inspect.signature(constructor).parameters
    assert list(parameters) == ['distance', 'v_max', 'a_max', 'j_max', 'duration'], name
    assert parameters['duration'].default is None
    profile = constructor(*REFERENCE_SEGMENT)
    assert profile.name == name
    assert profile == trajectory.make_profile(name, *REFERENCE_SEGMENT)
    assert profile.distance == REFERENCE_SEGMENT[0]


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_fraction_rises_from_zero_to_one(name, data):
  profile, _ = data.draw(profile_cases(name))
  fraction, velocity, _ = profile.sample(_times_around(profile))
  assert np.all(np.diff(fraction) >= 0.0)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert np.all(velocity >= 0.0)
  assert profile.sample(np.nextafter(0.0, -1.0)) == (0.0, 0.0, 0.0)
  assert profile.sample(profile.duration + 1.0) == (1.0, 0.0, 0.0)
  if name == 'step':
    assert profile.sample(0.0) == (0.0, 0.0, 0.0)
    assert profile.sample(np.nextafter(0.0, 1.0))[0] == 1.0
  elif profile.duration == 0.0:
    assert profile.sample(0.0) == (1.0, 0.0, 0.0)
  else:
    fraction, velocity, _ = profile.sample(0.0)
    assert fraction == 0.0
    assert velocity == (profile.distance / profile.duration if name == 'linear' else 0.0)
    assert profile.sample(profile.duration) == (1.0, 0.0, 0.0)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_peaks_stay_within_the_limits_its_shape_respects(name, data):
  profile, limits = data.draw(profile_cases(name))
  respected = RESPECTED_LIMIT_COUNT[name]
  peaks = _peaks(profile)
  for peak, limit in zip(peaks[:respected], limits):
    assert peak <= limit * (1.0 + PEAK_TOLERANCE)
  if profile.distance == 0.0:
    assert peaks == (0.0, 0.0, 0.0)
  else:
    assert all(peak == math.inf for peak in peaks[respected:])
  _, velocity, acceleration = profile.sample(_times_around(profile))
  for sampled, peak in ((velocity, peaks[0]), (np.abs(acceleration), peaks[1])):
    assert np.all(sampled <= peak * (1.0 + PEAK_TOLERANCE))
    if math.isfinite(peak):
      # The grid passes close to the peak, so the attribute is not an overestimate.
      assert np.max(sampled) >= 0.99 * peak


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_shortest_profile_reaches_one_of_its_limits(name, distance, v_max, a_max, j_max):
  limits = (v_max, a_max, j_max)
  profile = trajectory.make_profile(name, distance, *limits)
  respected = RESPECTED_LIMIT_COUNT[name]
  assert any(math.isclose(peak, limit, rel_tol=PEAK_TOLERANCE)
             for peak, limit in zip(_peaks(profile)[:respected], limits))


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_blend_shortest_durations_match_closed_forms(distance, v_max, a_max, j_max):
  limits = (v_max, a_max, j_max)
  assert trajectory.make_profile('linear', distance, *limits).duration == distance / v_max
  assert trajectory.make_profile('smoothstep', distance, *limits).duration == pytest.approx(
      max(1.5 * distance / v_max, math.sqrt(6.0 * distance / a_max)), rel=1e-12)
  assert trajectory.make_profile('quintic', distance, *limits).duration == pytest.approx(
      max(1.875 * distance / v_max, math.sqrt(10.0 / math.sqrt(3.0) * distance / a_max),
          (60.0 * distance / j_max)**(1.0 / 3.0)), rel=1e-12)
  assert trajectory.make_profile('step', distance, *limits).duration == 0.0


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_velocity_and_acceleration_match_finite_differences(name, data):
  profile, _ = data.draw(profile_cases(name, distance=positive_distances))
  duration, distance = profile.duration, profile.distance
  h = duration * 1e-6
  times = np.linspace(2 * h, duration - 2 * h, 501)
  fraction_after, velocity_after, acceleration_after = profile.sample(times + h)
  fraction_before, velocity_before, acceleration_before = profile.sample(times - h)
  _, velocity, acceleration = profile.sample(times)
  largest_acceleration = np.max(np.abs([acceleration_after, acceleration_before, acceleration]))
  rounding = 1e-9 * distance / duration
  np.testing.assert_allclose(
      distance * (fraction_after - fraction_before) / (2 * h), velocity, rtol=0.0,
      atol=largest_acceleration * h + 1e-7 * np.max(velocity) + rounding)
  # Where the acceleration does not jump inside the stencil; the difference
  # quotient is its mean over the stencil, within its change across it.
  change = np.abs(acceleration_after - acceleration_before)
  continuous = change <= 1e-3 * largest_acceleration
  error = np.abs((velocity_after - velocity_before) / (2 * h) - acceleration)
  assert np.all(error[continuous] <= change[continuous] + 1e-7 * largest_acceleration
                + rounding / duration)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(distance=positive_distances, v_max=speed_limits, a_max=acceleration_limits,
       j_max=jerk_limits, stretch=stretches)
def test_given_duration_stretches_the_shortest_shape(name, distance, v_max, a_max, j_max,
                                                     stretch):
  limits = (v_max, a_max, j_max)
  shortest = trajectory.make_profile(name, distance, *limits)
  assert trajectory.make_profile(name, distance, *limits, duration=shortest.duration) == shortest
  duration = shortest.duration * stretch
  stretched = trajectory.make_profile(name, distance, *limits, duration=duration)
  assert stretched.duration == duration
  assert stretched.name == name
  for order, (peak, stretched_peak) in enumerate(zip(_peaks(shortest), _peaks(stretched)),
                                                 start=1):
    if math.isinf(peak):
      assert math.isinf(stretched_peak)
    else:
      assert stretched_peak == pytest.approx(peak / stretch**order, rel=1e-9)
  normalised = np.linspace(0.0, 1.0, 101)
  np.testing.assert_allclose(stretched.sample(normalised * duration)[0],
                             shortest.sample(normalised * shortest.duration)[0],
                             rtol=0.0, atol=1e-9)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_duration_shorter_than_the_shortest_is_refused(name, distance, v_max, a_max, j_max):
  shortest = trajectory.make_profile(name, distance, v_max, a_max, j_max).duration
  message = (f'duration must be None or a finite number >= {shortest!r}, the shortest within'
             f' the limits, got {shortest * (1.0 - 1e-6)!r}')
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, distance, v_max, a_max, j_max,
                            duration=shortest * (1.0 - 1e-6))


@pytest.mark.parametrize('duration', [0.5, 1e-9, -1.0, math.nan, True, '0'])
def test_step_takes_no_time(duration):
  assert trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=0.0).duration == 0.0
  assert trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=0).duration == 0.0
  message = f'duration must be None or 0 for a step, which takes no time, got {duration!r}'
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=duration)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data(), normalised=normalised_times)
def test_profile_scalar_and_array_paths_agree_exactly(name, data, normalised):
  profile, _ = data.draw(profile_cases(name))
  duration = profile.duration
  times = np.concatenate([
      np.multiply(normalised, duration), _phase_boundaries(profile),
      [0.0, -0.0, duration, np.nextafter(duration, 0.0), np.nextafter(duration / 2, 0.0),
       -np.inf, np.inf]])
  array_values = profile.sample(times)
  assert all(values.shape == times.shape for values in array_values)
  for i, t in enumerate(times):
    scalar_values = profile.sample(float(t))
    assert all(type(value) is float for value in scalar_values)
    assert scalar_values == tuple(values[i] for values in array_values), t
    assert profile.sample(np.float64(t)) == scalar_values


@pytest.mark.parametrize('name', PROFILE_NAMES)
@pytest.mark.parametrize('shape', [(), (0,), (3,), (2, 3)])
def test_profile_outputs_have_the_shape_of_t(name, shape):
  profile = trajectory.make_profile(name, *REFERENCE_SEGMENT)
  times = np.full(shape, 0.4)
  values = profile.sample(times)
  assert [np.shape(value) for value in values] == [shape] * 3
  if times.size:
    assert tuple(float(np.ravel(value)[0]) for value in values) == profile.sample(0.4)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_survives_pickle_and_deepcopy(name, data):
  profile, _ = data.draw(profile_cases(name))
  times = _times_around(profile, n_points=101)
  for copy_ in (pickle.loads(pickle.dumps(profile)), copy.deepcopy(profile)):
    assert copy_ == profile
    assert hash(copy_) == hash(profile)
    assert _peaks(copy_) == _peaks(profile)
    for copied, original in zip(copy_.sample(times), profile.sample(times)):
      np.testing.assert_array_equal(copied, original)


@pytest.mark.parametrize('name', PROFILE_NAMES)
def test_profile_is_immutable_and_compares_by_value(name):
  profile = trajectory.make_profile(name, *REFERENCE_SEGMENT)
  with pytest.raises(AttributeError):
    profile.distance = 1.0  # pytype: disable=not-writable
  assert profile == trajectory.make_profile(name, *REFERENCE_SEGMENT)
  assert profile != trajectory.make_profile(name, 0.31, *REFERENCE_SEGMENT[1:])
  others = [trajectory.make_profile(other, *REFERENCE_SEGMENT)
            for other in PROFILE_NAMES if other != name]
  assert all(profile != other for other in others)


def test_blends_of_equal_numbers_differ():
  assert trajectory.QuinticProfile(0.3, 2.0) != trajectory.SmoothstepProfile(0.3, 2.0)
  assert trajectory.QuinticProfile(0.3, 2.0) == trajectory.QuinticProfile(0.3, 2.0)


# A step takes no time, so it has no duration to stretch to.
@pytest.mark.parametrize('name, duration', [
    (name, duration) for name in PROFILE_NAMES for duration in (None, 0.0, 1.5)
    if name != 'step' or not duration])
def test_zero_distance_does_not_move(name, duration):
  profile = trajectory.make_profile(name, 0.0, *REFERENCE_SEGMENT[1:], duration=duration)
  assert profile.duration == (duration or 0.0)
  assert _peaks(profile) == (0.0, 0.0, 0.0)
  fraction, velocity, acceleration = profile.sample(_times_around(profile))
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert np.all(np.diff(fraction) >= 0.0)
  if duration:
    assert profile.sample(0.0)[0] == 0.0
    assert profile.sample(duration / 2)[0] == 0.5
    assert profile.sample(duration) == (1.0, 0.0, 0.0)


def test_registry_trapezoid_is_trapezoid_profile():
  profile = trajectory.make_profile('trapezoid', *REFERENCE_SEGMENT)
  assert type(profile) is trajectory.TrapezoidProfile
  assert profile == trajectory.trapezoid_profile(*REFERENCE_SEGMENT[:3])
  assert profile.peak_velocity == REFERENCE_V_MAX
  assert profile.peak_acceleration == REFERENCE_A_MAX
  assert profile.peak_jerk == math.inf


def test_stretched_trapezoid_is_the_shortest_for_lowered_limits():
  stretched = trajectory.make_profile('trapezoid', *REFERENCE_SEGMENT, duration=4.0)
  stretch = 4.0 / trajectory.trapezoid_profile(*REFERENCE_SEGMENT[:3]).duration
  lowered = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX / stretch,
                                         REFERENCE_A_MAX / stretch**2)
  assert stretched.duration == 4.0
  np.testing.assert_allclose(stretched, lowered, rtol=1e-12)


# The fraction of each shape in normalised time u, and its first and second derivatives in u.
SHAPE_CLOSED_FORMS = {
    'linear': lambda u: (u, np.ones_like(u), np.zeros_like(u)),
    'quintic': lambda u: (10 * u**3 - 15 * u**4 + 6 * u**5,
                          30 * u**2 - 60 * u**3 + 30 * u**4,
                          60 * u - 180 * u**2 + 120 * u**3),
    'smoothstep': lambda u: (3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, 6 - 12 * u),
}
SHAPE_SAMPLES = {
    'linear': trajectory.linear_sample,
    'quintic': trajectory.quintic_sample,
    'smoothstep': trajectory.smoothstep_sample,
}


@pytest.mark.parametrize('name', list(SHAPE_CLOSED_FORMS))
@PROPERTY_SETTINGS
@given(distance=profile_distances, duration=durations, normalised=normalised_times)
def test_shaped_profiles_and_sample_functions_follow_their_closed_forms(name, distance, duration,
                                                                         normalised):
  times = np.concatenate([np.multiply(normalised, duration),
                          [0.0, duration / 2, np.nextafter(duration, 0.0), duration]])
  inside = (times >= 0.0) & (times < duration)
  fraction, slope, curvature = SHAPE_CLOSED_FORMS[name](np.clip(times / duration, 0.0, 1.0))
  expected = (np.where(inside, fraction, np.where(times < 0.0, 0.0, 1.0)),
              np.where(inside, distance / duration * slope, 0.0),
              np.where(inside, distance / duration**2 * curvature, 0.0))
  # Limits so high that every duration drawn is at least the shortest.
  profile = trajectory.make_profile(name, distance, 1e12, 1e12, 1e12, duration=duration)
  scales = (1.0, distance / duration, distance / duration**2)
  for values in (SHAPE_SAMPLES[name](times, duration, distance), profile.sample(times)):
    for sampled, closed_form, scale in zip(values, expected, scales):
      np.testing.assert_allclose(sampled, closed_form, rtol=0.0, atol=1e-12 * scale)


@pytest.mark.parametrize('name', [
    'trapezoidal', 'S-curve', '', 'Linear', None, 3, ('scurve',),
])
def test_make_profile_refuses_unknown_names(name):
  message = (f'profile {name!r} does not exist; available: step, linear, trapezoid, quintic,'
             ' smoothstep, scurve')
  with pytest.raises(errors.UnknownNameError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, *REFERENCE_SEGMENT)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@pytest.mark.parametrize('index, argument, value, allowed', [
    (0, 'distance', -0.1, '>= 0'),
    (0, 'distance', math.inf, '>= 0'),
    (0, 'distance', '0.3', '>= 0'),
    (1, 'v_max', 0.0, '> 0'),
    (1, 'v_max', math.nan, '> 0'),
    (2, 'a_max', -0.9, '> 0'),
    (2, 'a_max', True, '> 0'),
    (3, 'j_max', 0.0, '> 0'),
    (3, 'j_max', math.inf, '> 0'),
    (3, 'j_max', None, '> 0'),
])
def test_make_profile_refuses_bad_numbers_naming_them(name, index, argument, value, allowed):
  arguments = list(REFERENCE_SEGMENT)
  arguments[index] = value
  message = f'{argument} must be a finite number {allowed}, got {value!r}'
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, *arguments)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@pytest.mark.parametrize('duration', [math.nan, math.inf, -1.0, '2.0', True])
def test_make_profile_refuses_bad_durations(name, duration):
  message = f'^duration must be None or a finite number >= .*, got {re.escape(repr(duration))}$'
  with pytest.raises(errors.InvalidParameterError, match=message):
    trajectory.make_profile(name, *REFERENCE_SEGMENT, duration=duration)
