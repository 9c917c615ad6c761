"""Motion profiles for a straight Cartesian segment and for joint-space interpolation.

Pure, vectorised maths: no simulation. The `sample(t)` method of every profile
object, and every `*_sample` function, returns `(fraction, velocity,
acceleration)` at time `t` along a segment of length `distance`, where
`fraction` in [0, 1] is the dimensionless progress along the segment, and
`velocity` and `acceleration` are of the distance travelled
(`distance * d(fraction)/dt` and `distance * d^2(fraction)/dt^2`, m/s and
m/s^2 when the distance is in m).

Profile objects. `make_profile(name, distance, v_max, a_max, j_max,
duration=None)`, or equally `PROFILES[name](distance, v_max, a_max, j_max,
duration=None)`, returns an immutable profile that is picklable and compares
by value. Each has the attributes of `Profile`: `name` (its key in
`PROFILES`), `distance` (m), `duration` (s), `peak_velocity`,
`peak_acceleration` and `peak_jerk` (of the distance, m/s, m/s^2 and m/s^3;
`math.inf` where the shape jumps in velocity or acceleration), and the method
`sample(t)`. The names are:
  * `step`: an instantaneous jump, as `step_sample`.
  * `linear`: constant speed, as `linear_sample`; respects v_max.
  * `trapezoid`: accelerate at a_max, cruise at v_max, decelerate, or a
    triangle when the distance is too short to reach v_max; the shortest is
    the one `trapezoid_profile` gives, and it is sampled as `trapezoid_sample`.
  * `smoothstep`: the `smoothstep` blend, as `smoothstep_sample`; respects
    v_max and a_max.
  * `quintic`: the minimum-jerk blend, as `quintic_sample`; respects v_max,
    a_max and j_max.
  * `scurve`: jerk-limited, seven phases of jerk +j, 0, -j, 0, -j, 0, +j; the
    constant-acceleration phases vanish when a_max is out of reach, and the
    cruise when v_max is; respects v_max, a_max and j_max.
Without a duration a profile takes the shortest time within the limits its
shape respects (it ignores the others). Given a `duration`, it is the same
shape uniformly stretched in time to last exactly that long: with `k` the
ratio of the duration to the shortest, its velocities are divided by `k`, its
accelerations by `k^2` and its jerks by `k^3`, so a duration shorter than the
shortest is refused. A step takes no time, so its duration can only be 0.
A zero distance takes no time either; stretched to a duration, it keeps the
shape the profile tends to as the distance vanishes, at zero velocity.

Time conventions shared by every profile except the step:
  * `t < 0`: not started, `(0, 0, 0)`.
  * `t >= duration`: finished, `(1, 0, 0)`.
  * Each phase is the half-open interval `[start, end)`, so at a phase boundary
    the sample belongs to the phase that begins there (values are
    right-continuous). For instance the trapezoid reports `+a_max` at `t = 0`
    and the finished state at `t = duration`.
Profiles that are point-symmetric about their midpoint (all but the step and
linear) evaluate their second half measured back from the end, so the fraction
stays within [0, 1] and reaches exactly 1.

`t` may be a Python or NumPy real scalar, in which case three Python floats are
returned, or an array-like of any shape, in which case three float64 arrays of
that shape are returned. Both paths evaluate the same formulas in the same
order, so they agree exactly.
"""

import bisect
import dataclasses
import functools
import math
import numbers
import typing

import numpy as np

from cx4_suite import errors

# Normalised time (dimensionless, in [0, 1]) about which the quintic,
# smoothstep and S-curve blends are point-symmetric; past it they are
# evaluated from the end.
_BLEND_MIDPOINT = 0.5

# Peaks of the blends' first, second and third derivatives with respect to
# normalised time u = t / duration (dimensionless); an infinite one jumps.
_QUINTIC_PEAKS = (1.875, 10.0 / math.sqrt(3.0), 60.0)
_SMOOTHSTEP_PEAKS = (1.5, 6.0, math.inf)
# Of the linear profile: its velocity jumps at both ends.
_LINEAR_PEAKS = (1.0, math.inf, math.inf)
# Each of the S-curve's four jerk phases lasts this part of its duration when
# the distance vanishes, so that neither a_max nor v_max is reached.
_VANISHING_SCURVE_JERK_PART = 0.25

# (fraction, velocity, acceleration) outside a segment's time span.
_NOT_STARTED = (0.0, 0.0, 0.0)
_FINISHED = (1.0, 0.0, 0.0)

# NumPy dtype kinds accepted as real numbers: signed, unsigned, floating.
_REAL_DTYPE_KINDS = 'iuf'


class Profile(typing.Protocol):
  """The interface of every motion profile that `make_profile` returns."""

  @property
  def name(self) -> str:
    """Its key in `PROFILES`."""

  @property
  def distance(self) -> float:
    """Length of the segment, m, >= 0."""

  @property
  def duration(self) -> float:
    """Time from the start of the motion to its end, s, >= 0."""

  @property
  def peak_velocity(self) -> float:
    """Largest speed along the segment, m/s; `math.inf` if the position jumps."""

  @property
  def peak_acceleration(self) -> float:
    """Largest magnitude of the acceleration, m/s^2; `math.inf` if the velocity jumps."""

  @property
  def peak_jerk(self) -> float:
    """Largest magnitude of the jerk, m/s^3; `math.inf` if the acceleration jumps."""

  def sample(self, t) -> tuple:
    """Returns `(fraction, velocity, acceleration)` at time `t` (s); see the module docstring."""


class TrapezoidProfile(typing.NamedTuple):
  """Timing of a trapezoidal (or degenerate triangular) velocity profile over one segment.

  The profile named `trapezoid`; see `Profile`. Stretched by a factor `k` to a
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
    """Returns the state at time `t`; see `trapezoid_sample`."""
    if self.a_max == 0.0:
      # A vanishing distance stretched to a duration, as a blend in normalised time.
      return _piecewise(t, _half_ends(self.duration), _BLEND_PHASES,
                        (_triangle, self.duration, self.distance))
    # Plain-float path for the per-step scalar call, as in `_piecewise`, over
    # the phases and phase ends of the array path below: comparing with each
    # end in turn picks the phase that `_piecewise`'s bisection would.
    if _is_real_scalar(t):
      time = _scalar_real('t', t)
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
  """An instantaneous jump at `t = 0`, the profile named `step`; see `Profile` and `step_sample`.

  Its peaks are infinite, as the position jumps, or 0 for a zero distance.
  """

  name: typing.ClassVar[str] = 'step'
  duration: typing.ClassVar[float] = 0.0  # s
  distance: float  # m, >= 0
  _shape_peaks = (math.inf, math.inf, math.inf)

  def sample(self, t):
    """Returns the state at time `t`; see `step_sample`."""
    return _step(t)


@dataclasses.dataclass(frozen=True)
class _PiecewiseProfile(_ShapePeaks):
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
    """Returns `(fraction, velocity, acceleration)` at time `t` (s); see the module docstring."""
    return _piecewise(t, self._phase_ends, self._phases, self._parameters)


@dataclasses.dataclass(frozen=True)
class LinearProfile(_PiecewiseProfile):
  """Constant speed over `duration`, the profile named `linear`; see `Profile`, `linear_sample`."""

  name: typing.ClassVar[str] = 'linear'
  _shape_peaks = _LINEAR_PEAKS

  def __post_init__(self):
    self._set_phases((self.duration,), (_moving_linearly,), (self.duration, self.distance))


@dataclasses.dataclass(frozen=True)
class QuinticProfile(_PiecewiseProfile):
  """The minimum-jerk blend over `duration`, the profile named `quintic`; see `quintic_sample`."""

  name: typing.ClassVar[str] = 'quintic'
  _shape_peaks = _QUINTIC_PEAKS

  def __post_init__(self):
    self._set_phases(_half_ends(self.duration), _BLEND_PHASES,
                     (_quintic, self.duration, self.distance))


@dataclasses.dataclass(frozen=True)
class SmoothstepProfile(_PiecewiseProfile):
  """The smoothstep blend over `duration`, the profile named `smoothstep`; see `smoothstep`."""

  name: typing.ClassVar[str] = 'smoothstep'
  _shape_peaks = _SMOOTHSTEP_PEAKS

  def __post_init__(self):
    self._set_phases(_half_ends(self.duration), _BLEND_PHASES,
                     (_smoothstep, self.duration, self.distance))


@dataclasses.dataclass(frozen=True)
class SCurveProfile(_PiecewiseProfile):
  """A jerk-limited profile of seven phases, the profile named `scurve`; see `Profile`.

  The phases have jerk `+j, 0, -j, 0, -j, 0, +j`: four jerk phases of
  `t_jerk`, two constant-acceleration phases of `t_accel` and a cruise of
  `t_cruise` between them. Like the blends, it is point-symmetric about its
  midpoint.
  """

  name: typing.ClassVar[str] = 'scurve'
  t_jerk: float  # s, length of each jerk phase, > 0 unless the duration is 0
  t_accel: float  # s, length of each constant-acceleration phase, 0 when a_max is not reached
  t_cruise: float  # s, length of the cruise, 0 when v_max is not reached

  def __post_init__(self):
    if self.duration > 0.0:
      blend = _scurve_blend(self.t_jerk / self.duration, self.t_accel / self.duration)
    else:
      blend = _scurve_blend(_VANISHING_SCURVE_JERK_PART, 0.0)
    self._set_phases(_half_ends(self.duration), _BLEND_PHASES,
                     (blend, self.duration, self.distance))

  @property
  def _shape_peaks(self) -> tuple:
    """The peaks of its blend, which its phase lengths set."""
    blend, _, _ = self._parameters
    return blend.peaks


def make_profile(name, distance, v_max, a_max, j_max, duration=None) -> Profile:
  """Returns the profile `name` over `distance`, as `PROFILES[name]` makes it.

  Args:
    name: A key of `PROFILES`.
    distance: Length of the segment, m, finite and >= 0.
    v_max: Speed limit, m/s, finite and > 0.
    a_max: Acceleration limit, m/s^2, finite and > 0.
    j_max: Jerk limit, m/s^3, finite and > 0.
    duration: None for the shortest duration within the limits the profile
      respects, else the duration, s, at least that shortest (0 or None for
      a step).

  Returns:
    The profile; see `Profile` and the module docstring.

  Raises:
    UnknownNameError (a ValueError): if `name` is not a key of `PROFILES`.
    InvalidParameterError (a ValueError): if a number is out of its allowed range.
  """
  if not isinstance(name, str) or name not in PROFILES:
    raise errors.UnknownNameError(
        f'profile {name!r} does not exist; available: {", ".join(PROFILES)}')
  return PROFILES[name](distance, v_max, a_max, j_max, duration)


def _make_step(distance, v_max, a_max, j_max, duration=None) -> StepProfile:
  """Returns a jump over `distance`, m; the limits are checked but cannot be respected."""
  distance, _, _, _ = _limits(distance, v_max, a_max, j_max)
  if duration is not None and _finite_float(duration) != 0.0:
    raise errors.InvalidParameterError(
        f'duration must be None or 0 for a step, which takes no time, got {duration!r}')
  return StepProfile(distance)


def _make_trapezoid(distance, v_max, a_max, j_max, duration=None) -> TrapezoidProfile:
  """Returns the trapezoid over `distance`, m, shortest within `v_max` and `a_max`."""
  distance, v_max, a_max, _ = _limits(distance, v_max, a_max, j_max)
  shortest = trapezoid_profile(distance, v_max, a_max)
  duration = _checked_duration(duration, shortest.duration)
  if duration == shortest.duration:
    return shortest
  if shortest.duration == 0.0:
    # A distance that vanishes (or rounds its duration to 0) has no stretch factor.
    return TrapezoidProfile(distance, 0.0, 0.0, 0.5 * duration, 0.0, 0.0, duration)
  stretch = duration / shortest.duration
  return TrapezoidProfile(distance, v_max / stretch, a_max / stretch / stretch,
                          shortest.t_acc * stretch, shortest.t_cruise * stretch,
                          shortest.v_peak / stretch, duration)


def _make_shaped(profile_class, distance, v_max, a_max, j_max, duration=None) -> _PiecewiseProfile:
  """Returns `profile_class` over `distance`, m, shortest within the limits its shape keeps.

  `profile_class` is the `linear`, `quintic` or `smoothstep` profile's class;
  its shape keeps the limits on the derivatives whose peaks are finite.
  """
  distance, v_max, a_max, j_max = _limits(distance, v_max, a_max, j_max)
  shortest = _blend_shortest(distance, (v_max, a_max, j_max), profile_class._shape_peaks)
  return profile_class(distance, _checked_duration(duration, shortest))


def _make_scurve(distance, v_max, a_max, j_max, duration=None) -> SCurveProfile:
  """Returns the S-curve over `distance`, m, time-optimal within all three limits."""
  distance, v_max, a_max, j_max = _limits(distance, v_max, a_max, j_max)
  t_jerk, t_accel, t_cruise = _scurve_phase_times(distance, v_max, a_max, j_max)
  shortest = 2.0 * (2.0 * t_jerk + t_accel) + t_cruise
  duration = _checked_duration(duration, shortest)
  if shortest == 0.0:
    # A distance that vanishes (or rounds its duration to 0) has no stretch factor.
    return SCurveProfile(distance, duration, _VANISHING_SCURVE_JERK_PART * duration, 0.0, 0.0)
  stretch = duration / shortest
  return SCurveProfile(distance, duration, t_jerk * stretch, t_accel * stretch,
                       t_cruise * stretch)


# Profile names and their constructors, `constructor(distance, v_max, a_max, j_max, duration=None)`.
PROFILES = {
    'step': _make_step,
    'linear': functools.partial(_make_shaped, LinearProfile),
    'trapezoid': _make_trapezoid,
    'quintic': functools.partial(_make_shaped, QuinticProfile),
    'smoothstep': functools.partial(_make_shaped, SmoothstepProfile),
    'scurve': _make_scurve,
}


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
    InvalidParameterError (a ValueError): if an argument is not a finite number in its allowed range.
  """
  distance = _non_negative_number('distance', distance)
  v_max = _positive_number('v_max', v_max)
  a_max = _positive_number('a_max', a_max)
  t_acc = v_max / a_max
  d_acc = 0.5 * a_max * t_acc * t_acc
  if 2.0 * d_acc <= distance:
    t_cruise = (distance - 2.0 * d_acc) / v_max
    return TrapezoidProfile(distance, v_max, a_max, t_acc, t_cruise, v_max,
                            2.0 * t_acc + t_cruise)
  t_acc = math.sqrt(distance / a_max)
  return TrapezoidProfile(distance, v_max, a_max, t_acc, 0.0, a_max * t_acc,
                          2.0 * t_acc)


def trapezoid_sample(profile: TrapezoidProfile, t):
  """Returns the state along a trapezoidal profile at time `t`.

  Phases are `[0, t_acc)` accelerating at `+a_max`, `[t_acc, t_acc + t_cruise)`
  cruising at `v_peak`, `[t_acc + t_cruise, duration)` decelerating at
  `-a_max`; see the module docstring for times outside `[0, duration)`.

  Args:
    profile: A profile made by `trapezoid_profile`.
    t: Time since the start of the segment, s: a real scalar or an array.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `t` is not real or contains NaN.
  """
  return profile.sample(t)


def linear_sample(t, duration, distance=1.0):
  """Returns the state along a constant-speed segment at time `t`.

  Inside `[0, duration)` the velocity is `distance / duration` and the
  acceleration 0. The velocity jumps at both ends; the accelerations there are
  impulses, which are not represented.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  duration, distance = _timed_segment(duration, distance)
  return LinearProfile(distance, duration).sample(t)


def step_sample(t, distance=1.0):
  """Returns the state of an instantaneous jump at `t = 0`.

  The fraction is 0 for `t <= 0` and 1 for `t > 0`; this is the one profile
  whose boundary sample belongs to the earlier side. Velocity and acceleration
  are 0 everywhere: the jump is an impulse, which is not represented.

  Args:
    t: Time since the jump, s: a real scalar or an array.
    distance: Length of the jump, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `distance` is out of range, or `t` is not real or contains NaN.
  """
  _non_negative_number('distance', distance)
  return _step(t)


def quintic_sample(t, duration, distance=1.0):
  """Returns the state along a quintic (minimum-jerk) segment at time `t`.

  The fraction is `10 u^3 - 15 u^4 + 6 u^5` with `u = t / duration`, so
  velocity and acceleration are zero at both ends.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  duration, distance = _timed_segment(duration, distance)
  return QuinticProfile(distance, duration).sample(t)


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
  start = _joint_vector('q0', q0)
  end = _joint_vector('qf', qf)
  if start.shape != end.shape:
    raise errors.InvalidParameterError(
        f'q0 and qf must have the same shape, got {start.shape} and {end.shape}')
  if isinstance(n_points, bool) or not isinstance(n_points, numbers.Integral) or n_points < 2:
    raise errors.InvalidParameterError(f'n_points must be an integer >= 2, got {n_points!r}')
  s = np.linspace(0.0, 1.0, int(n_points))[:, np.newaxis]
  change = end - start
  # Rows past the midpoint are measured back from `qf`, so both ends are exact.
  return np.where(s < _BLEND_MIDPOINT,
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
  if _is_real_scalar(x):
    value = min(max(_scalar_real('x', x), 0.0), 1.0)
    if value < _BLEND_MIDPOINT:
      return _smoothstep_shape(value)
    return 1.0 - _smoothstep_shape(1.0 - value)
  values = np.clip(_array_real('x', x), 0.0, 1.0)
  return np.where(values < _BLEND_MIDPOINT,
                  _smoothstep_shape(values),
                  1.0 - _smoothstep_shape(1.0 - values))


def smoothstep_sample(t, duration, distance=1.0):
  """Returns the state along a smoothstep segment at time `t`.

  The fraction is `smoothstep(t / duration)`, so the velocity is zero at both
  ends; the acceleration is `6 distance / duration^2` at the start and jumps
  to 0 at the end.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  duration, distance = _timed_segment(duration, distance)
  return SmoothstepProfile(distance, duration).sample(t)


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
  # floats and branches; the array one evaluates every phase and selects.
  # Both call the same phase functions on the same values, so they agree.
  if _is_real_scalar(t):
    time = _scalar_real('t', t)
    if time < 0.0:
      return _NOT_STARTED
    if time >= phase_ends[-1]:
      return _FINISHED
    # The phase that `time` lies in is the first whose end is past it.
    return phases[bisect.bisect_right(phase_ends, time)](parameters, time)
  times = _array_real('t', t)
  duration = phase_ends[-1]
  before = times < 0.0
  if not np.any(~before & (times < duration)):
    return _outside_only(before)
  # Clipping keeps infinities out of the phase formulas; in-span times are unchanged.
  inside = np.clip(times, 0.0, duration)
  conditions = [before] + [times < end for end in phase_ends]
  values = [phase(parameters, inside) for phase in phases]
  return tuple(
      np.select(conditions, [not_started] + [value[i] for value in values], finished)
      for i, (not_started, finished) in enumerate(zip(_NOT_STARTED, _FINISHED)))


def _outside_only(before):
  """Returns the state arrays when no time lies inside the segment's span."""
  fraction = np.where(before, _NOT_STARTED[0], _FINISHED[0])
  return fraction, np.zeros(before.shape), np.zeros(before.shape)


def _step(t):
  """State of a jump at `t = 0`, without checking a distance."""
  # Plain-float path for the per-step scalar call, as in `_piecewise`.
  if _is_real_scalar(t):
    return (1.0 if _scalar_real('t', t) > 0.0 else 0.0), 0.0, 0.0
  times = _array_real('t', t)
  return np.where(times > 0.0, 1.0, 0.0), np.zeros(times.shape), np.zeros(times.shape)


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


@dataclasses.dataclass(frozen=True)
class _CubicBlend:
  """The first half of a point-symmetric blend made of cubic pieces in normalised time `u`.

  Called with `u` in [0, 1/2], a float or an array, it returns the blend and
  its first and second derivatives with respect to `u`, like `_quintic`. The
  blend is capped at one half, its value at the midpoint: rounding could
  otherwise overshoot it, and the fraction would dip where the halves meet.
  """

  starts: tuple  # where each piece after the first begins, non-decreasing, in (0, 1/2]
  pieces: tuple  # (start, blend, slope, curvature, third derivative) of each piece at its start
  peaks: tuple  # largest magnitudes of the slope, curvature and third derivative

  def __call__(self, u):
    """Returns the blend and its first and second derivatives with respect to `u` at `u`."""
    if isinstance(u, float):
      blend, slope, curvature = _cubic_piece(self.pieces[bisect.bisect_right(self.starts, u)], u)
      return min(blend, _BLEND_MIDPOINT), slope, curvature
    table = np.asarray(self.pieces).T
    blend, slope, curvature = _cubic_piece(
        table[:, np.searchsorted(self.starts, u, side='right')], u)
    return np.minimum(blend, _BLEND_MIDPOINT), slope, curvature


def _cubic_piece(piece, u):
  """Returns a cubic piece `(start, blend, slope, curvature, third)` and two derivatives at `u`."""
  start, blend, slope, curvature, third = piece
  w = u - start
  return (blend + w * (slope + w * (0.5 * curvature + w * (third / 6.0))),
          slope + w * (curvature + w * (0.5 * third)),
          curvature + w * third)


def _scurve_blend(jerk_part, accel_part) -> _CubicBlend:
  """Returns the S-curve's shape given its phase lengths as parts of the duration.

  Args:
    jerk_part: Length of each jerk phase over the duration, in (0, 1/4].
    accel_part: Length of each constant-acceleration phase over the duration,
      >= 0, with `4 jerk_part + 2 accel_part <= 1` (the rest is the cruise).

  Returns:
    The first half of the blend: rising jerk, constant acceleration, falling
    jerk, then half the cruise.
  """
  ramp = 2.0 * jerk_part + accel_part  # normalised end of the acceleration
  # Covering half the distance over half the duration fixes the cruise slope;
  # the slope is gained at a constant curvature over `jerk_part + accel_part`.
  slope = 1.0 / (1.0 - ramp)
  curvature = slope / (jerk_part + accel_part)
  third = curvature / jerk_part
  rising = (0.0, 0.0, 0.0, 0.0, third)
  steady = (jerk_part,) + _cubic_piece(rising, jerk_part)[:2] + (curvature, 0.0)
  easing_start = jerk_part + accel_part
  easing = (easing_start,) + _cubic_piece(steady, easing_start)[:2] + (curvature, -third)
  cruise = (ramp, _cubic_piece(easing, ramp)[0], slope, 0.0, 0.0)
  return _CubicBlend((jerk_part, easing_start, ramp), (rising, steady, easing, cruise),
                     (slope, curvature, third))


def _scurve_phase_times(distance, v_max, a_max, j_max):
  """Returns `(t_jerk, t_accel, t_cruise)`, s, of the time-optimal rest-to-rest S-curve.

  The peak acceleration is `a_max` unless `v_max * j_max < a_max^2` or the
  distance is under `2 a_max^3 / j_max^2`; the peak speed is `v_max` unless
  the distance is under the one covered speeding up to `v_max` and back.

  Args:
    distance: Length of the segment, m, >= 0.
    v_max: Speed limit, m/s, > 0.
    a_max: Acceleration limit, m/s^2, > 0.
    j_max: Jerk limit, m/s^3, > 0.
  """
  if distance == 0.0:
    return 0.0, 0.0, 0.0
  if v_max * j_max >= a_max * a_max:
    t_jerk = a_max / j_max
    t_accel = max(v_max / a_max - t_jerk, 0.0)
  else:
    t_jerk = math.sqrt(v_max / j_max)
    t_accel = 0.0
  ramp = 2.0 * t_jerk + t_accel  # s, from rest to v_max
  if distance >= v_max * ramp:
    return t_jerk, t_accel, max(distance / v_max - ramp, 0.0)
  if distance >= 2.0 * a_max * (a_max / j_max) ** 2:
    # v_peak^2 + (a_max^2 / j_max) v_peak = a_max distance, solved without cancellation.
    jerk_speed = a_max * a_max / j_max  # m/s, gained over the two jerk phases alone
    v_peak = 2.0 * a_max * distance / (
        jerk_speed + math.sqrt(jerk_speed * jerk_speed + 4.0 * a_max * distance))
    return a_max / j_max, max(v_peak / a_max - a_max / j_max, 0.0), 0.0
  return (0.5 * distance / j_max) ** (1.0 / 3.0), 0.0, 0.0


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


_BLEND_PHASES = (_rising, _settling)


def _half_ends(duration):
  """Phase ends of a blended segment: its midpoint and its end, s."""
  return _BLEND_MIDPOINT * duration, duration


def _timed_segment(duration, distance):
  """Returns `(duration, distance)` as floats after checking their ranges."""
  return _positive_number('duration', duration), _non_negative_number('distance', distance)


def _limits(distance, v_max, a_max, j_max):
  """Returns a profile's distance and limits as floats after checking their ranges."""
  return (_non_negative_number('distance', distance), _positive_number('v_max', v_max),
          _positive_number('a_max', a_max), _positive_number('j_max', j_max))


def _checked_duration(duration, shortest) -> float:
  """Returns `duration` (s) as a float if finite and >= `shortest`; None gives `shortest`."""
  if duration is None:
    return shortest
  number = _finite_float(duration)
  if number is None or number < shortest:
    raise errors.InvalidParameterError(
        f'duration must be None or a finite number >= {shortest!r}, the shortest within the'
        f' limits, got {duration!r}')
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


def _is_real_scalar(value) -> bool:
  """Whether `value` is a real scalar (a bool is not)."""
  return type(value) is float or (
      isinstance(value, numbers.Real) and not isinstance(value, bool))


def _finite_float(value):
  """Returns `value` as a finite float, or None if it is not a finite real number."""
  if not _is_real_scalar(value):
    return None
  try:
    number = float(value)
  except OverflowError:
    return None
  return number if math.isfinite(number) else None


def _positive_number(name, value) -> float:
  """Returns `value` as a float if it is a finite number > 0."""
  number = _finite_float(value)
  if number is None or number <= 0.0:
    raise errors.InvalidParameterError(f'{name} must be a finite number > 0, got {value!r}')
  return number


def _non_negative_number(name, value) -> float:
  """Returns `value` as a float if it is a finite number >= 0."""
  number = _finite_float(value)
  if number is None or number < 0.0:
    raise errors.InvalidParameterError(f'{name} must be a finite number >= 0, got {value!r}')
  return number


def _scalar_real(name, value) -> float:
  """Returns a real scalar as a float if it is not NaN."""
  number = float(value)
  if math.isnan(number):
    raise errors.InvalidParameterError(
        f'{name} must be a real number or an array of real numbers without NaN, got {value!r}')
  return number


def _array_real(name, value) -> np.ndarray:
  """Returns an array-like of real numbers as a float64 array if it has no NaN."""
  allowed = f'{name} must be a real number or an array of real numbers without NaN'
  try:
    array = np.asarray(value)
  except ValueError:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}') from None
  if array.dtype.kind not in _REAL_DTYPE_KINDS:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r} (dtype {array.dtype})')
  array = array.astype(np.float64, copy=False)
  nan_count = int(np.count_nonzero(np.isnan(array)))
  if nan_count:
    raise errors.InvalidParameterError(f'{allowed}, got {nan_count} NaN value(s) in an array of shape {array.shape}')
  return array


def _joint_vector(name, value) -> np.ndarray:
  """Returns a 1-D sequence of finite real numbers as a float64 array."""
  allowed = f'{name} must be a 1-D sequence of finite real numbers'
  try:
    array = np.asarray(value)
  except ValueError:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}') from None
  if array.dtype.kind not in _REAL_DTYPE_KINDS or array.ndim != 1:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}')
  array = array.astype(np.float64)
  if not np.all(np.isfinite(array)):
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}')
  return array
