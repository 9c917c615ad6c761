"""How long a plan takes: each motion's segment and every other state's control steps."""

import numpy as np

from cx4_suite import motion
from cx4_suite.plans.states import DWELLS, GRASP, RELEASE, WAIT


def segment(start, target, params, control_timestep):
  """Returns the `motion.Segment` of a motion from `start` to `target` (m), as the machine
  times it: the plan's profile and limits, sampled every `control_timestep` s."""
  return motion.Segment(start, target - start, params.profile, params.limits, control_timestep)


def grip_steps(params, control_timestep):
  """Returns the control steps the gripper takes to close or to open (at least one)."""
  return max(motion.steps_of(params.grip_time, control_timestep), 1)


def state_steps(state, primitive, params, control_timestep):
  """Returns the control steps state `state` of `primitive` lasts as timed ahead: a dwell's,
  a grip's, a wait's (a conditional wait: at most); 0 for a motion (its segment times it)
  and DONE."""
  if state in DWELLS:
    return motion.steps_of(params.dwell, control_timestep)
  if state in (GRASP, RELEASE):
    return grip_steps(params, control_timestep)
  if state == WAIT:
    return motion.steps_of(primitive.seconds, control_timestep)
  return 0


def planned_steps(plan, params, start, points, control_timestep, settle_time=0.0):
  """Returns the control steps `plan` takes from tool position `start` through its `points`
  (`waypoints`): each motion as the machine times it (`segment`), every other state as
  `state_steps` times it, and `settle_time` (s); a friction grasp's wait for the fingers
  to hold is not counted."""
  steps = 0
  previous = np.asarray(start, dtype=float)
  for waypoint in points:
    steps += segment(previous, waypoint.point, params, control_timestep).n_steps
    previous = waypoint.point
  steps += sum(state_steps(state, primitive, params, control_timestep)
               for primitive in plan for state in primitive.states)
  return steps + motion.steps_of(settle_time, control_timestep)
