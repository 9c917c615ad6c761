"""Every cx4 task's reward: a section a task, each formula beside its doc.

Pure functions of plain floats, one control step at a time (they run every
step). The sections: the gaussian tolerance of `move` and `track` (the tool
point on its command) and of the scripted pick-and-place (the object on its
goal); the one form of every agent task's reward (`paid`); `reach`'s shaping;
`hold`; and the agents' pick-and-place, staged and dense or sparse, with `batch`
to recompute its rewards over many steps.

Every agent task pays in one Markov form, a function of the step's state alone
(`paid`): 1 while the task succeeds, its shaping s in [0, 1) otherwise (0 for the
sparse reward); where the episode ends on success (`terminate_on_success`), one
less: every step before success costs 1 - s > 0 and success, which ends the
episode, costs nothing. Either way no continuation that does not succeed earns
as much as succeeding now, undiscounted or with any discount in (0, 1].
"""

import math
from typing import NamedTuple

import numpy as np

from cx4_suite import plans

REWARDS = ('dense', 'sparse')  # the rewards an agent task offers

# ---- The gaussian tolerance: move, track and the scripted pick-and-place ----------------
#
#   tolerance(x) = 1                                         if x <= upper
#                = exp(-1/2 ((x - upper) / margin * s)^2)    otherwise,
#   s = sqrt(-2 ln VALUE_AT_MARGIN), so that tolerance(upper + margin) = VALUE_AT_MARGIN.

VALUE_AT_MARGIN = 0.1  # reward at `margin` beyond the bounds, as dm_control's default
_GAUSSIAN_SCALE = math.sqrt(-2 * math.log(VALUE_AT_MARGIN))
TRACKING_TOLERANCE = 0.002  # m, tool point to commanded point for full reward
TRACKING_MARGIN = 0.05  # m, over which the tracking reward falls off
PLACE_MARGIN = 0.3  # m beyond the success distance over which the scripted reward falls off


def gaussian_tolerance(x, upper, margin):
  """Returns dm_control's `rewards.tolerance(x, (0, upper), margin, 'gaussian')` for x >= 0.

  The library function handles arrays and checks its arguments on every call,
  about 30 us a control step; this is the same formula for one number (a test
  compares the two).
  """
  if x <= upper:
    return 1.0
  distance = (x - upper) / margin * _GAUSSIAN_SCALE
  return math.exp(-0.5 * distance * distance)


def tracking(error):
  """Returns the reward of a tool point `error` (m) from its command: 1 within
  TRACKING_TOLERANCE, VALUE_AT_MARGIN at TRACKING_MARGIN beyond it."""
  return gaussian_tolerance(error, TRACKING_TOLERANCE, TRACKING_MARGIN)


def object_on_goal(distance, success_distance):
  """Returns the scripted pick-and-place's reward of an object `distance` (m) from the goal: 1
  within `success_distance`, VALUE_AT_MARGIN at PLACE_MARGIN beyond it."""
  return gaussian_tolerance(distance, success_distance, PLACE_MARGIN)


# ---- The one form of an agent's reward ---------------------------------------------------
#
#   paid = 1                  if the step succeeds
#        = s                  otherwise, s in [0, 1) the task's shaping (sparse: s = 0)
#   minus 1 where the episode ends on success: rewards in [-1, 0], 0 on success.


def paid(succeeded, shaping, ends_on_success):
  """Returns an agent's reward for a step that `succeeded` or earned `shaping` (in [0, 1)),
  one less where the episode ends on success."""
  reward = 1.0 if succeeded else shaping
  return reward - 1.0 if ends_on_success else reward


# ---- reach: the tool point to a target ---------------------------------------------------
#
#   success = distance < tolerance
#   dense shaping  = TARGET_WEIGHT max(0, 1 - distance / shaping_range)   (linear: informative
#                    at every distance a target starts from, and below TARGET_WEIGHT)
#   sparse shaping = 0
#
# `shaping_range` covers the distances the task's targets start from, with a margin, and no
# more: the steeper the shaping, the more a step towards the target pays (reach's targets
# start 5-30 cm away, TARGET_RANGE; reach_easy's within 15 cm, 0.2 m).

TARGET_WEIGHT = 0.9  # the dense shaping stays below this: with termination a step costs >= 0.1
TARGET_RANGE = 0.5  # m: reach's shaping range


def reach_shaping(kind, distance, shaping_range=TARGET_RANGE):
  """Returns reach's shaping of `kind` ('dense' or 'sparse') with the tool point `distance` (m)
  from its target, falling to 0 at `shaping_range` (m)."""
  if kind == 'sparse':
    return 0.0
  return TARGET_WEIGHT * max(0.0, 1.0 - distance / shaping_range)


# ---- hold: the arm at its home pose ------------------------------------------------------
#
#   success = error < success_error
#   shaping = max(0, 1 - error / POSE_ERROR_SCALE)   (below 1 short of success)
#   with `error` the mean absolute arm joint error from the home pose (rad); hold's episodes
#   do not end on success, so its reward is `paid(success, shaping, False)`, in [0, 1].

POSE_ERROR_SCALE = 0.5  # rad: a mean joint error this large or larger is shaped 0


def hold_shaping(error):
  """Returns hold's shaping with the arm `error` (rad, the mean joint error) from its pose."""
  return max(0.0, 1.0 - error / POSE_ERROR_SCALE)


# ---- The agents' pick-and-place: staged and dense, or sparse -----------------------------
#
# `achieved` is the object's centre, `desired` where its centre rests once
# placed (the goal, plus the object's half-size up). With d_xy and dz the
# horizontal and vertical offsets from `desired` to `achieved`:
#
#   placed   = d_xy <= tolerance_xy and |dz| <= tolerance_z
#   success  = placed and released and object_speed < REST_SPEED and not collided
#   reach    = 1 - tanh(REACH_SCALE * reach_distance)      (tool point to grasp point)
#   rho      = d_xy + |dz| + 2 max(CLEARANCE - dz, 0) * min(d_xy / NEAR_GOAL, 1)
#              (the path still to go: up to the clearance height unless over the
#               goal, across, and down)
#   transport = 1 - tanh(rho / TRANSPORT_SCALE)
#
#   dense  = 1                                              if success
#          = HOLD_BASE + TRANSPORT_WEIGHT * transport       if held or placed
#          = REACH_WEIGHT * reach + GRIP_WEIGHT * closure   otherwise
#   sparse = 1 if success else 0
#   and, as every agent's reward (`paid`), one less where the episode ends on success.
#
# The stages follow the expert's episode: reaching raises `reach`; closing the
# fingers on the object raises `closure` (the fingers' closing fraction while
# the object is between them); the grasp lifts the reward above every
# unheld value (REACH_WEIGHT + GRIP_WEIGHT = HOLD_BASE); lifting lowers rho by
# the height gained (up to CLEARANCE), carrying by the distance crossed, placing
# by the height lowered, and success gives 1. Every value lies in [0, 1], every value short of
# success in [0, HOLD_BASE + TRANSPORT_WEIGHT].
#
# `batch` computes them over many steps, so that a Gymnasium goal-conditioned
# wrapper can recompute rewards for other goals (hindsight relabelling) from the
# achieved goals, the desired goals and the steps' `RewardTerms`.

REST_SPEED = plans.AT_REST_SPEED  # m/s: an object slower than this is at rest
REACH_SCALE = 10.0  # 1/m
REACH_WEIGHT = 0.3
GRIP_WEIGHT = 0.1
HOLD_BASE = REACH_WEIGHT + GRIP_WEIGHT  # the least reward while held: no unheld value exceeds it
TRANSPORT_WEIGHT = 0.5
TRANSPORT_SCALE = 0.3  # m
CLEARANCE = 0.15  # m the object is lifted above its resting height at the goal to carry it
NEAR_GOAL = 0.05  # m: closer than this horizontally, the clearance counts for less


class RewardTerms(NamedTuple):
  """What a step's reward depends on besides the achieved and desired goals."""
  reach_distance: float  # m, tool point to the grasp point
  closure: float  # in [0, 1], how far the fingers closed on the object between them
  held: bool  # the gripper holds the object (weld on, or both pads squeezing)
  released: bool  # no weld and no finger pad touching the object
  object_speed: float  # m/s
  collided: bool = False  # the robot or the object has touched an obstacle this episode


class Tolerance(NamedTuple):
  """How close to where it should rest the object's centre must come (m)."""
  xy: float  # horizontally
  z: float  # vertically


def offsets(achieved, desired):
  """Returns (d_xy, dz): the horizontal distance and the height of `achieved` over `desired`."""
  ax, ay, az = achieved
  gx, gy, gz = desired
  return math.hypot(ax - gx, ay - gy), az - gz


def placed(achieved, desired, tolerance):
  """Returns whether the object's centre lies within `tolerance` of where it should rest."""
  d_xy, dz = offsets(achieved, desired)
  return d_xy <= tolerance.xy and abs(dz) <= tolerance.z


def placed_at_rest(achieved, desired, released, object_speed, tolerance):
  """Returns whether the object rests, released, where it should: the success predicate."""
  return bool(placed(achieved, desired, tolerance) and released and object_speed < REST_SPEED)


def success(achieved, desired, terms, tolerance):
  """Returns whether the object rests, released, where it should, and nothing has touched
  an obstacle."""
  return not terms.collided and placed_at_rest(achieved, desired, terms.released,
                                               terms.object_speed, tolerance)


def transport(achieved, desired):
  """Returns the transport progress in [0, 1]: 1 once the object rests where it should."""
  return _transport(*offsets(achieved, desired))


def _transport(d_xy, dz):
  """`transport` of the offsets (d_xy, dz) of the object from where it rests."""
  still_to_climb = max(CLEARANCE - dz, 0.0) * min(d_xy / NEAR_GOAL, 1.0)
  return 1.0 - math.tanh((d_xy + abs(dz) + 2.0 * still_to_climb) / TRANSPORT_SCALE)


def dense(achieved, desired, terms, tolerance):
  """Returns the staged dense reward in [0, 1] (see the section's head)."""
  d_xy, dz = offsets(achieved, desired)  # once: `success`, `placed` and `transport` in one
  on_target = d_xy <= tolerance.xy and abs(dz) <= tolerance.z
  if (on_target and terms.released and terms.object_speed < REST_SPEED
      and not terms.collided):
    return 1.0
  if terms.held or on_target:
    return HOLD_BASE + TRANSPORT_WEIGHT * _transport(d_xy, dz)
  reach = 1.0 - math.tanh(REACH_SCALE * terms.reach_distance)
  return REACH_WEIGHT * reach + GRIP_WEIGHT * terms.closure


def sparse(achieved, desired, terms, tolerance):
  """Returns 1.0 where the episode has succeeded, else 0.0."""
  return 1.0 if success(achieved, desired, terms, tolerance) else 0.0


FUNCTIONS = {'dense': dense, 'sparse': sparse}


def batch(function, achieved, desired, terms, tolerance, ends_on_success):
  """Returns `paid` of `function` for each row: `achieved` and `desired` (n, 3) or (3,), `terms`
  one or n of them. A single row gives a float, n rows an (n,) array."""
  achieved, desired = np.asarray(achieved, dtype=float), np.asarray(desired, dtype=float)
  if achieved.ndim == 1:
    return paid_by(function, achieved.tolist(), desired.tolist(), terms, tolerance,
                   ends_on_success)
  return np.array([paid_by(function, a, d, t, tolerance, ends_on_success)
                   for a, d, t in zip(achieved.tolist(), desired.tolist(), terms)])


def paid_by(function, achieved, desired, terms, tolerance, ends_on_success):
  """Returns the pick-and-place reward `function` ('dense' or 'sparse' of FUNCTIONS, 1 on
  success) as `paid` pays it: one less where the episode ends on success."""
  reward = function(achieved, desired, terms, tolerance)
  return reward - 1.0 if ends_on_success else reward
