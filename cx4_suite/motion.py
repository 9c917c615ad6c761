"""Straight Cartesian motions of the tool point, timed by a profile of `trajectory.PROFILES`.

Every motion of the cx4 tasks (the state machine's segments, the 21.1 and 21.6
moves, the reach expert) is a `Segment`: a start, an end, and a profile sampled
once per control step.
"""

import math

import numpy as np

from cx4_suite import trajectory
from cx4_suite import validation

# Limits a task accepts for its motions: below these a plan would take minutes
# of simulated time (v_max = 1e-6 m/s gave a 0.3 m move 14.6 million steps).
V_MAX_RANGE = (0.01, 2.0)  # m/s
A_MAX_RANGE = (0.05, 50.0)  # m/s^2
J_MAX_RANGE = (0.5, 5000.0)  # m/s^3
# The chapter's limits, the tasks' defaults: the pick-and-place and the 21.6 tracking
# cruise at V_MAX, the 21.1 move (and the 21.2 figure of its profile) at MOVE_V_MAX.
V_MAX = 0.07  # m/s
MOVE_V_MAX = 0.18  # m/s
A_MAX = 0.9  # m/s^2
J_MAX = 5.0  # m/s^3, the S-curve's jerk limit: A_MAX reached in 0.18 s
MIN_SEGMENT = 1e-5  # m: a shorter segment is treated as already travelled


def check_limits(v_max, a_max, j_max=J_MAX):
  """Returns (v_max, a_max, j_max) as floats after checking each against its range."""
  return (validation.number_in_range('v_max', v_max, *V_MAX_RANGE, low_inclusive=True),
          validation.number_in_range('a_max', a_max, *A_MAX_RANGE, low_inclusive=True),
          validation.number_in_range('j_max', j_max, *J_MAX_RANGE, low_inclusive=True))


def check_profile(profile):
  """Returns `profile` if it names a profile of `trajectory.PROFILES`."""
  return validation.choice('profile', profile, tuple(trajectory.PROFILES))


class Segment:
  """One straight motion from `start` by `delta` (m), sampled every `control_timestep` s."""

  def __init__(self, start, delta, profile, limits, control_timestep, duration=None):
    """Args:
      start: where the segment starts (m).
      delta: the vector from its start to its end (m).
      profile: a name of `trajectory.PROFILES`.
      limits: (v_max, a_max, j_max) in m/s, m/s^2, m/s^3.
      control_timestep: s between two samples.
      duration: None for the profile's shortest time within the limits, or its
        duration (s).
    """
    self.start = np.array(start, dtype=float)
    self.delta = np.array(delta, dtype=float)
    self.profile = trajectory.make_profile(profile, float(np.linalg.norm(self.delta)), *limits,
                                           duration=duration)
    self._dt = control_timestep
    self.n_steps = max(math.ceil(self.profile.duration / control_timestep), 1)
    self._fractions = None  # of steps 0 .. n_steps, sampled at the first `fraction` asked for
    self._positions = None  # of steps 0 .. n_steps, made at the first `positions` asked for

  @property
  def travelled(self):
    """Whether the segment is too short to move along (under MIN_SEGMENT)."""
    return self.profile.distance < MIN_SEGMENT

  def fraction(self, step):
    """Returns the fraction of the segment travelled `step` control steps after the start."""
    if 0 <= step <= self.n_steps:
      return self.fractions()[step]
    return self.profile.sample(step * self._dt)[0]

  def fractions(self):
    """Returns the fractions travelled at steps 0 .. n_steps, a list of floats.

    One vectorised sample of every step, the first time it is asked for: the machine,
    the IK follower and its knots all read the same steps.
    """
    if self._fractions is None:
      self._fractions = self.profile.sample(np.arange(self.n_steps + 1) * self._dt)[0].tolist()
    return self._fractions

  def position(self, step):
    """Returns the commanded position `step` control steps after the start."""
    return self.start + self.fraction(step) * self.delta

  def positions(self, count=None):
    """Returns the commanded positions of steps 0 .. count - 1 (None: 0 .. n_steps, made
    once) as one read-only (count, 3) array, row for row equal to `position` of each step."""
    if count is None:
      if self._positions is None:
        self._positions = self.positions(self.n_steps + 1)
      return self._positions
    fractions = np.empty(count)
    known = min(count, self.n_steps + 1)
    fractions[:known] = self.fractions()[:known]
    if count > known:
      fractions[known:] = self.profile.sample(np.arange(known, count) * self._dt)[0]
    positions = self.start + fractions[:, np.newaxis] * self.delta
    positions.setflags(write=False)
    return positions

  def knot_after(self, step, fraction, spacing):
    """Returns the last step (from `step` on, at most `n_steps`) whose position lies within
    `spacing` (m) along the segment of the one at `fraction`, and that step's fraction."""
    reach = fraction + spacing / self.profile.distance if self.profile.distance else math.inf
    if step > self.n_steps:
      return step, self.fraction(step)
    fractions, knot = self.fractions(), step
    while knot < self.n_steps and fractions[knot + 1] <= reach:
      knot += 1
    return knot, fractions[knot]


def steps_of(seconds, control_timestep):
  """Returns the number of whole control steps in `seconds`."""
  return int(round(seconds / control_timestep))
