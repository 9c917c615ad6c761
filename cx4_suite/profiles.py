"""The motion profiles but the S-curve, the blends they are made of, and how every profile
is sampled; `trajectory` is their public face and states the conventions they share.

Each profile here and in `scurve` is a shape in time over one segment, sampled
phase by phase: a plain-float path for the scalar time of a control step, and
an array path that evaluates the same phase functions on the same values, so
the two agree exactly.
"""

import bisect
import dataclasses
import math
import typing

import numpy as np

from cx4_suite import errors
from cx4_suite import validation

# Normalised time (dimensionless, in [0, 1]) about which the quintic,
# smoothstep and S-curve blends are point-symmetric; past it they are
# evaluated from the end.
BLEND_MIDPOINT = 0.5

# Peaks of the blends' first, second and third derivatives with respect to
# normalised time u = t / duration (dimensionless); an infinite one jumps.
_QUINTIC_PEAKS = (1.875, 10.0 / math.sqrt(3.0), 60.0)
_SMOOTHSTEP_PEAKS = (1.5, 6.0, math.inf)
# Of the linear profile: its velocity jumps at both ends.
_LINEAR_PEAKS = (1.0, math.inf, math.inf)

# (fraction, velocity, acceleration) outside a segment's time span.
_NOT_STARTED = (0.0, 0.0, 0.0)
_FINISHED = (1.0, 0.0, 0.0)


class TrapezoidProfile(typing.NamedTuple):
  """Timing of a trapezoidal (or degenerate triangular) velocity profile over one segment.

  The profile named `trapezoid`; see `trajectory.Profile`. Stretched by a factor `k` to a
  longer duration, it is the shortest profile for the limits lowered to
  `v_max / k` and `a_max / k^2`, which its `v_max` and `a_max` then hold; a
  zero distance stretched to a duration is a triangle with both of them 0.
  """

  distance: float  # m, >= 0
  v_max: float  # m/s, the cruise-speed limit the timing is the shortest for
  a_max: float  # m/s^2, the acceleration of both ramps
  t_acc: float  # s, length of the acceleration phase (= deceleration phase)
  t_cruise: float  # s, 0.0 for a triangle
  v_peak: float  # m/s, reached: v_max (trapezoid) or sqrt(distance * a_max) (triangle)
  duration: float  # s, 2 * t_acc + t_cruise

  name = 'trapezoid'

  @property
  def is_triangle(self) -> bool:
    """Whether the profile has no cruise phase (the peak speed lasts an instant)."""
    return self.t_cruise == 0.0

  @property
  def peak_velocity(self) -> float:
    """Largest speed, m/s: `v_peak` (infinite if a nonzero distance rounds its duration to 0)."""
    return self.v_peak if self.duration > 0.0 else _jump_peak(self.distance)

  @property
  def peak_acceleration(self) -> float:
    """Largest magnitude of the acceleration, m/s^2: `a_max` (0 for a zero distance)."""
    return self.a_max if self.duration > 0.0 else _jump_peak(self.distance)

  @property
  def peak_jerk(self) -> float:
    """Largest magnitude of the jerk, m/s^3: infinite, as the acceleration jumps (0 without one)."""
    return _jump_peak(self.peak_acceleration)

  def sample(self, t):
    """Returns `(fraction, velocity, acceleration)` at time `t` (s): accelerating at
    `+a_max` over `[0, t_acc)`, cruising at `v_peak` over `[t_acc, t_acc + t_cruise)`,
    then decelerating at `-a_max` until the duration."""
    if self.a_max == 0.0:
      # A vanishing distance stretched to a duration, as a blend in normalised time.
      return _piecewise(t, half_ends(self.duration), BLEND_PHASES,
                        (_triangle, self.duration, self.distance))
    # Plain-float path for the per-step scalar call, as in `_piecewise`, over
    # the phases and phase ends of the array path below: comparing with each
    # end in turn picks the phase that `_piecewise`'s bisection would.
    time = validation.real_scalar('t', t)
    if time is not None:
      if time < 0.0:
        return _NOT_STARTED
      if time < self.t_acc:
        return _accelerating(self, time)
      if time < self.t_acc + self.t_cruise:
        return _cruising(self, time)
      if time < self.duration:
        return _decelerating(self, time)
      return _FINISHED
    phase_ends = (self.t_acc, self.t_acc + self.t_cruise, self.duration)
    return _piecewise(t, phase_ends, _TRAPEZOID_PHASES, self)


class _ShapePeaks:
  """The peaks of a profile that is a shape in normalised time scaled to its distance and duration.

  A subclass gives `_shape_peaks`: the peaks of its shape's first, second and
  third derivatives with respect to normalised time, `math.inf` where one jumps.
  """

  _shape_peaks: typing.ClassVar[tuple]

  @property
  def peak_velocity(self) -> float:
    """Largest speed along the segment, m/s; `math.inf` if the position jumps."""
    return _scaled_peak(self, 1, self._shape_peaks[0])

  @property
  def peak_acceleration(self) -> float:
    """Largest magnitude of the acceleration, m/s^2; `math.inf` if the velocity jumps."""
    return _scaled_peak(self, 2, self._shape_peaks[1])

  @property
  def peak_jerk(self) -> float:
    """Largest magnitude of the jerk, m/s^3; `math.inf` if the acceleration jumps."""
    return _scaled_peak(self, 3, self._shape_peaks[2])


@dataclasses.dataclass(frozen=True)
class StepProfile(_ShapePeaks):
  """An instantaneous jump at `t = 0`, the profile named `step`; see `trajectory.Profile`.

  The fraction is 0 for `t <= 0` and 1 for `t > 0`: the one profile whose
  boundary sample belongs to the earlier side. Velocity and acceleration are 0
  everywhere, the jump being an impulse, which is not represented; its peaks
  are infinite, or 0 for a zero distance.
  """

  name: typing.ClassVar[str] = 'step'
  duration: typing.ClassVar[float] = 0.0  # s
  distance: float  # m, >= 0
  _shape_peaks = (math.inf, math.inf, math.inf)

  def sample(self, t):
    """Returns `(fraction, velocity, acceleration)` at time `t` (s)."""
    # Plain-float path for the per-step scalar call, as in `_piecewise`.
    time = validation.real_scalar('t', t)
    if time is not None:
      return (1.0 if time > 0.0 else 0.0), 0.0, 0.0
    times = validation.real_array('t', t)
    return np.where(times > 0.0, 1.0, 0.0), np.zeros(times.shape), np.zeros(times.shape)


@dataclasses.dataclass(frozen=True)
class PiecewiseProfile(_ShapePeaks):
  """Base of the profiles sampled by `_piecewise`, with their phases worked out once."""

  distance: float  # m, >= 0
  duration: float  # s, > 0 unless the distance is 0 (or so small it rounds the duration to 0)
  _phase_ends: tuple = dataclasses.field(init=False, repr=False, compare=False)
  _phases: tuple = dataclasses.field(init=False, repr=False, compare=False)
  _parameters: tuple = dataclasses.field(init=False, repr=False, compare=False)

  def _set_phases(self, phase_ends, phases, parameters):
    """Stores the arguments `sample` passes to `_piecewise`; for `__post_init__`."""
    object.__setattr__(self, '_phase_ends', phase_ends)
    object.__setattr__(self, '_phases', phases)
    object.__setattr__(self, '_parameters', parameters)

  def sample(self, t):
    """Returns `(fraction, velocity, acceleration)` at time `t` (s); see `trajectory`."""
    return _piecewise(t, self._phase_ends, self._phases, self._parameters)


@dataclasses.dataclass(frozen=True)
class LinearProfile(PiecewiseProfile):
  """Constant speed over `duration`, the profile named `linear`; see `trajectory.Profile`.

  Inside `[0, duration)` the velocity is `distance / duration` and the
  acceleration 0; the velocity jumps at both ends, where the accelerations are
  impulses, which are not represented.
  """

  name: typing.ClassVar[str] = 'linear'
  _shape_peaks = _LINEAR_PEAKS

  def __post_init__(self):
    self._set_phases((self.duration,), (_moving_linearly,), (self.duration, self.distance))


@dataclasses.dataclass(frozen=True)
class QuinticProfile(PiecewiseProfile):
  """The minimum-jerk blend over `duration`, the profile named `quintic`; see `trajectory.Profile`.

  The fraction is `10 u^3 - 15 u^4 + 6 u^5` with `u = t / duration`, so the
  velocity and the acceleration are 0 at both ends.
  """

  name: typing.ClassVar[str] = 'quintic'
  _shape_peaks = _QUINTIC_PEAKS

  def __post_init__(self):
    self._set_phases(half_ends(self.duration), BLEND_PHASES,
                     (_quintic, self.duration, self.distance))


@dataclasses.dataclass(frozen=True)
class SmoothstepProfile(PiecewiseProfile):
  """The smoothstep blend over `duration`, the profile named `smoothstep`; see `trajectory.Profile`.

  The fraction is `smoothstep(t / duration)`, so the velocity is 0 at both
  ends; the acceleration is `6 distance / duration^2` at the start and jumps to
  0 at the end.
  """

  name: typing.ClassVar[str] = 'smoothstep'
  _shape_peaks = _SMOOTHSTEP_PEAKS

  def __post_init__(self):
    self._set_phases(half_ends(self.duration), BLEND_PHASES,
                     (_smoothstep, self.duration, self.distance))


def make_step(distance, v_max, a_max, j_max, duration=None) -> StepProfile:
  """Returns a jump over `distance`, m; the limits are checked but cannot be respected."""
  distance, _, _, _ = checked_limits(distance, v_max, a_max, j_max)
  if duration is not None and validation.finite_number(duration) != 0.0:
    raise validation.invalid('duration', 'must be None or 0 for a step, which takes no time',
                             duration)
  return StepProfile(distance)


def make_trapezoid(distance, v_max, a_max, j_max, duration=None) -> TrapezoidProfile:
  """Returns the trapezoid over `distance`, m, shortest within `v_max` and `a_max`."""
  distance, v_max, a_max, _ = checked_limits(distance, v_max, a_max, j_max)
  shortest = _shortest_trapezoid(distance, v_max, a_max)
  duration = checked_duration(duration, shortest.duration)
  if duration == shortest.duration:
    return shortest
  if shortest.duration == 0.0:
    # A distance that vanishes (or rounds its duration to 0) has no stretch factor.
    return TrapezoidProfile(distance, 0.0, 0.0, 0.5 * duration, 0.0, 0.0, duration)
  stretch = duration / shortest.duration
  return TrapezoidProfile(distance, v_max / stretch, a_max / stretch / stretch,
                          shortest.t_acc * stretch, shortest.t_cruise * stretch,
                          shortest.v_peak / stretch, duration)


def make_shaped(profile_class, distance, v_max, a_max, j_max, duration=None) -> PiecewiseProfile:
  """Returns `profile_class` over `distance`, m, shortest within the limits its shape keeps.

  `profile_class` is the `linear`, `quintic` or `smoothstep` profile's class;
  its shape keeps the limits on the derivatives whose peaks are finite.
  """
  distance, v_max, a_max, j_max = checked_limits(distance, v_max, a_max, j_max)
  shortest = _blend_shortest(distance, (v_max, a_max, j_max), profile_class._shape_peaks)
  return profile_class(distance, checked_duration(duration, shortest))


def trapezoid_profile(distance, v_max, a_max) -> TrapezoidProfile:
  """Returns the shortest profile covering `distance` within the speed and acceleration limits.

  The profile accelerates at `a_max`, cruises at `v_max`, then decelerates at
  `a_max` to rest. When `distance` is too short to reach `v_max`
  (`distance < v_max**2 / a_max`) it is a triangle that peaks at
  `sqrt(distance * a_max)`. A zero distance gives a profile of duration 0.

  Args:
    distance: Length of the segment, m, finite and >= 0.
    v_max: Cruise-speed limit, m/s, finite and > 0.
    a_max: Acceleration (and deceleration) limit, m/s^2, finite and > 0.

  Returns:
    The profile's timing.

  Raises:
    InvalidParameterError (a ValueError): if an argument is not a finite number in its
      allowed range.
  """
  return _shortest_trapezoid(validation.non_negative('distance', distance),
                             validation.positive('v_max', v_max),
                             validation.positive('a_max', a_max))


def _shortest_trapezoid(distance, v_max, a_max) -> TrapezoidProfile:
  """Returns `trapezoid_profile` of a distance and limits already checked, as floats."""
  t_acc = v_max / a_max
  d_acc = 0.5 * a_max * t_acc * t_acc
  if 2.0 * d_acc <= distance:
    t_cruise = (distance - 2.0 * d_acc) / v_max
    return TrapezoidProfile(distance, v_max, a_max, t_acc, t_cruise, v_max,
                            2.0 * t_acc + t_cruise)
  t_acc = math.sqrt(distance / a_max)
  return TrapezoidProfile(distance, v_max, a_max, t_acc, 0.0, a_max * t_acc,
                          2.0 * t_acc)


def quintic_interpolation(q0, qf, n_points) -> np.ndarray:
  """Returns `n_points` joint configurations from `q0` to `qf` along a quintic blend.

  Row `i` is `q0 + (qf - q0) * (10 s^3 - 15 s^4 + 6 s^5)` with
  `s = linspace(0, 1, n_points)[i]`; the first row equals `q0` and the last
  equals `qf` exactly.

  Args:
    q0: Start configuration, a 1-D sequence of finite numbers.
    qf: End configuration, finite, of the same shape as `q0`.
    n_points: Number of rows, an integer >= 2.

  Returns:
    A float64 array of shape `(n_points, len(q0))`.

  Raises:
    InvalidParameterError (a ValueError): if `q0` or `qf` is not a finite 1-D vector, their shapes
      differ, or `n_points` is not an integer >= 2.
  """
  start = validation.vector('q0', q0, None)
  end = validation.vector('qf', qf, None)
  if start.shape != end.shape:
    raise errors.InvalidParameterError(
        f'q0 and qf must have the same shape, got {start.shape} and {end.shape}')
  s = np.linspace(0.0, 1.0, validation.integer('n_points', n_points, 2))[:, np.newaxis]
  change = end - start
  # Rows past the midpoint are measured back from `qf`, so both ends are exact.
  return np.where(s < BLEND_MIDPOINT,
                  start + change * _quintic_shape(s),
                  end - change * _quintic_shape(1.0 - s))


def smoothstep(x):
  """Returns `x^2 (3 - 2x)` with `x` clipped to [0, 1].

  Above one half it is evaluated as `1 - smoothstep(1 - x)` (the same
  polynomial), which keeps the result within [0, 1] and point-symmetric.

  Args:
    x: A real scalar or an array.

  Returns:
    A Python float for a scalar `x`, else a float64 array shaped like `x`.

  Raises:
    InvalidParameterError (a ValueError): if `x` is not real or contains NaN.
  """
  # Plain-float path for scalars, as in `_piecewise`; both paths use the same formula.
  value = validation.real_scalar('x', x)
  if value is not None:
    value = min(max(value, 0.0), 1.0)
    if value < BLEND_MIDPOINT:
      return _smoothstep_shape(value)
    return 1.0 - _smoothstep_shape(1.0 - value)
  values = np.clip(validation.real_array('x', x), 0.0, 1.0)
  return np.where(values < BLEND_MIDPOINT,
                  _smoothstep_shape(values),
                  1.0 - _smoothstep_shape(1.0 - values))


def _piecewise(t, phase_ends, phases, parameters):
  """Returns `(fraction, velocity, acceleration)` of a segment made of consecutive phases.

  Args:
    t: Time, s: a real scalar or an array.
    phase_ends: Non-decreasing end time of each phase, s; the last is the duration.
      Phase `i` covers `[phase_ends[i-1], phase_ends[i])`, the first from 0.
    phases: One function per phase, `phase(parameters, t)`, returning that
      phase's `(fraction, velocity, acceleration)`.
    parameters: Passed to every phase function.

  Returns:
    Three Python floats for a scalar `t`, else three float64 arrays shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `t` is not real or contains NaN.
  """
  # Two paths: the scalar one runs once per control step, so it uses plain
  # floats and branches; the array one evaluates each phase on the times that lie
  # in it. Both call the same phase functions on the same values, so they agree.
  time = validation.real_scalar('t', t)
  if time is not None:
    if time < 0.0:
      return _NOT_STARTED
    if time >= phase_ends[-1]:
      return _FINISHED
    # The phase that `time` lies in is the first whose end is past it.
    return phases[bisect.bisect_right(phase_ends, time)](parameters, time)
  times = validation.real_array('t', t)
  # In time order each phase is one run of the times: its bounds are where its start and
  # end fall, the scalar path's comparisons (a time at an end belongs to the next phase).
  order = np.argsort(times, axis=None, kind='stable')
  ordered = times.ravel()[order]
  bounds = np.searchsorted(ordered, (0.0,) + tuple(phase_ends), side='left').tolist()
  states = [np.empty(ordered.size) for _ in range(3)]
  for state, not_started, finished in zip(states, _NOT_STARTED, _FINISHED):
    state[:bounds[0]] = not_started
    state[bounds[-1]:] = finished
  for phase, low, high in zip(phases, bounds, bounds[1:]):
    if high > low:
      for state, value in zip(states, phase(parameters, ordered[low:high])):
        state[low:high] = value
  results = []
  for state in states:
    result = np.empty(times.shape)
    result.ravel()[order] = state
    results.append(result)
  return tuple(results)


def _accelerating(profile, t):
  """State in the trapezoid's acceleration phase."""
  return 0.5 * profile.a_max * t * t / profile.distance, profile.a_max * t, profile.a_max


def _cruising(profile, t):
  """State in the trapezoid's cruise phase."""
  return profile.v_peak * (t - 0.5 * profile.t_acc) / profile.distance, profile.v_peak, 0.0


def _decelerating(profile, t):
  """State in the trapezoid's deceleration phase, measured back from the end."""
  remaining = profile.duration - t
  return (1.0 - 0.5 * profile.a_max * remaining * remaining / profile.distance,
          profile.a_max * remaining, -profile.a_max)


_TRAPEZOID_PHASES = (_accelerating, _cruising, _decelerating)


def _moving_linearly(segment, t):
  """State inside a constant-speed segment given as `(duration, distance)`."""
  duration, distance = segment
  return t / duration, distance / duration, 0.0


def _quintic_shape(u):
  """The quintic blend `10 u^3 - 15 u^4 + 6 u^5`."""
  return u * u * u * (10.0 + u * (6.0 * u - 15.0))


def _quintic(u):
  """The quintic blend of `u` and its first and second derivatives with respect to `u`."""
  return (_quintic_shape(u),
          30.0 * u * u * (1.0 - u) * (1.0 - u),
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u))


def _smoothstep_shape(u):
  """The smoothstep blend `u^2 (3 - 2u)`."""
  return u * u * (3.0 - 2.0 * u)


def _smoothstep(u):
  """The smoothstep blend of `u` and its first and second derivatives with respect to `u`."""
  return _smoothstep_shape(u), 6.0 * u * (1.0 - u), 6.0 - 12.0 * u


def _triangle(u):
  """The triangle blend, `2 u^2` in its first half, and its first and second derivatives in `u`.

  It is the trapezoid's shape in the limit of a vanishing distance.
  """
  return 2.0 * u * u, 4.0 * u, 4.0


def _rising(blended_segment, t):
  """State in the first half of a blended segment `(blend, duration, distance)`."""
  blend, duration, distance = blended_segment
  shape, slope, curvature = blend(t / duration)
  return shape, distance / duration * slope, distance / duration / duration * curvature


def _settling(blended_segment, t):
  """State in the second half of a blended segment, using the blend's point symmetry.

  Measuring from the far end keeps the fraction within [0, 1] where the
  polynomial evaluated directly would round to just above 1.
  """
  blend, duration, distance = blended_segment
  shape, slope, curvature = blend(1.0 - t / duration)
  return 1.0 - shape, distance / duration * slope, -(distance / duration / duration * curvature)


BLEND_PHASES = (_rising, _settling)


def half_ends(duration):
  """Phase ends of a blended segment: its midpoint and its end, s."""
  return BLEND_MIDPOINT * duration, duration


def checked_limits(distance, v_max, a_max, j_max):
  """Returns a profile's distance and limits as floats after checking their ranges."""
  return (validation.non_negative('distance', distance), validation.positive('v_max', v_max),
          validation.positive('a_max', a_max), validation.positive('j_max', j_max))


def checked_duration(duration, shortest) -> float:
  """Returns `duration` (s) as a float if finite and >= `shortest`; None gives `shortest`."""
  if duration is None:
    return shortest
  number = validation.finite_number(duration)
  if number is None or number < shortest:
    raise validation.invalid(
        'duration', f'must be None or a finite number >= {shortest!r}, the shortest within the'
        ' limits', duration)
  return number


def _blend_shortest(distance, limits, peaks) -> float:
  """Returns the shortest duration, s, keeping a shape's time derivatives within `limits`.

  `peaks[k - 1]` is the peak of the shape's k-th derivative with respect to
  normalised time; an infinite one cannot be limited and is left out.
  """
  return max((peak * distance / limit) ** (1.0 / order)
             for order, (peak, limit) in enumerate(zip(peaks, limits), start=1)
             if math.isfinite(peak))


def _scaled_peak(profile, order, peak) -> float:
  """Returns the peak `order`-th time derivative of the distance along `profile`.

  `peak` is the one of its shape with respect to normalised time. A zero
  distance has no motion, so its peaks are 0 even where the shape's are not;
  a nonzero one whose duration rounds to 0 is a jump, so its peaks are infinite.
  """
  if profile.distance == 0.0:
    return 0.0
  if profile.duration == 0.0:
    return math.inf
  rate = peak * profile.distance
  # Dividing once per order, as `duration ** order` can underflow to 0.
  for _ in range(order):
    rate /= profile.duration
  return rate


def _jump_peak(distance) -> float:
  """Returns the peak derivative of a jump over `distance`: infinite, or 0 for no jump."""
  return math.inf if distance > 0.0 else 0.0


