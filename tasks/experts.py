"""The packaged experts of the agent tasks: policies that decide from the observation alone.

An expert is a policy, `expert(time_step) -> action`, bound to one
environment's task and physics. Every decision it takes is a function of the
task's observation at that step (`act(observation)`): which phase it is in
follows from conditions the observation shows (the tool over the object, the
arm settled, the fingers closed, the weld on, the object on the goal), never
from a timer or a memory of earlier steps, so a policy that sees the same
observations can imitate it (benchmarks/learning.py clones one). A plan with
`move_to` positions adds the one fact it reads besides: the plan's route
through the episode's start (`routes`), which of whose points the tool has
passed follows from where it is (`expert_routes`, which refuses at load a route the expert
could not stay past on). Called with
anything, a dm_env `TimeStep` or a Gymnasium observation, flattened or not, it
reads the task's observation of the current physics itself.

It is a controller of its own, not the scripted tasks' state machine
(`fsm.Machine`): the machine counts dwells and grip steps and remembers the
grasp's offset, which no observation shows, so an agent could not imitate it.
Changing the machine does not change the experts. An expert demonstrates; it is
not return-optimal: it cruises at CRUISE_SPEED or REFERENCE_SPEED, and a
full-speed reach or a push of the cube onto its goal succeeds sooner and earns
more (tests/test_success_pays_best.py).

Motions are a lead law (`lead_target`): the commanded tool position runs
ahead of the tool point towards the phase's waypoint by what the servos' lag
needs for the speed wanted now (speeding up and slowing down at ACCELERATION,
cruising at CRUISE_SPEED), and sits on the waypoint once it is nearer than
that; the servos' overdamped response then brings the tool in without
overshoot. Under a friction grasp closing fingers are asked for CLOSE_STEP less
than their opening, so they meet the object gently; the weld grasp closes at once. `phase` names
the last decision's phase (`PICK_PLACE_PHASES`, `REACH_PHASES`).
"""

import math

import numpy as np

from cx4_suite import ik
from cx4_suite import model
from cx4_suite import plans
from cx4_suite.tasks import common
from cx4_suite.tasks import expert_routes

CRUISE_SPEED = 0.1  # m/s the lead law asks for; the tool overshoots it early in a motion
REFERENCE_SPEED = 0.15  # m/s a Cartesian reference cruises at (3 mm a step)
ACCELERATION = 1.0  # m/s^2, speeding up and slowing down
MIN_LAG = 0.06  # s: stiff servos (kp 3200) still trail by this, their transient's length
SPEED_UP_TIME = 0.1  # s: the speed wanted is the tool's own plus what ACCELERATION adds in this
CLOSE_STEP = 0.002  # m the closing fingers' target runs inside their opening
TURN_LEAD = 0.1  # rad the commanded finger axis leads the fingers' (joint actions)
ALIGNED = 0.003  # m: the tool (or carried object) this close horizontally is over its target
STILL_ALIGNED = 0.008  # m: a tool or a carried object this close horizontally goes on down
PLACED_XY = 0.004  # m from over the goal within which a lowered object is let go
STALLED_PLACE = 0.9  # of the task's tolerance: where a stalled lowered object is let go
AT_GRASP = 0.004  # m from the grasp point: close enough to close the fingers
CLOSING_REACH = 0.008  # m from the grasp point within which a closing grasp goes on
SETTLED_SPEED = 0.01  # m/s: a tool slower than this has settled
FINGERS_STILL = 0.01  # m/s: fingers slower than this squeeze as hard as they will
OPEN_FRACTION = 0.9  # of the finger travel: open enough to pass around the object
CLOSED_FRACTION = 0.1  # of the finger travel: closed on nothing
TURN_ALIGNED = 0.03  # rad between the finger axis and the object's face normal
PLACED_HEIGHT = 0.002  # m from the resting height at which the object is let go
LIFTED = 0.003  # m: an object this far above the floor has left it
LOWERING = 0.002  # m below the carry height: a carried object near the goal is on its way down

PICK_PLACE_PHASES = ('approach', 'descend', 'close', 'reopen', 'lift', 'carry', 'lower',
                     'open', 'retreat')
REACH_PHASES = ('reach',)


def servo_lag(physics):
  """Returns how long (s) the tool point trails its servo targets: (kv + joint damping) / kp
  of the slowest joint, a target this long ahead of a joint at its speed keeping that
  speed once steady, and at least MIN_LAG, how long stiffer servos' transient lasts."""
  model = physics.model
  actuators = physics.arm_actuator_ids
  kp = model.actuator_gainprm[actuators, 0]
  kv = -model.actuator_biasprm[actuators, 2]
  damping = model.dof_damping[physics.arm_dof_adr]
  return max(MIN_LAG, float(np.max((kv + damping) / kp)))


def lead_target(tool, velocity, waypoint, lag):
  """Returns the commanded tool position (m, three floats): the point towards `waypoint`
  that the servos' `lag` (s) turns into the speed the motion should have now, or
  `waypoint` itself once it is nearer than that.

  The speed is the cruise, the tool's own speed gained by ACCELERATION over
  SPEED_UP_TIME, or the speed from which ACCELERATION stops the tool at the
  waypoint, the least of the three.
  """
  dx, dy, dz = (w - t for w, t in zip(waypoint, tool))
  distance = math.sqrt(dx * dx + dy * dy + dz * dz)
  speed = math.sqrt(sum(v * v for v in velocity))
  wanted = min(CRUISE_SPEED, speed + ACCELERATION * SPEED_UP_TIME,
               math.sqrt(2.0 * ACCELERATION * distance))
  lead = wanted * lag
  if distance <= lead:
    return [float(w) for w in waypoint]
  scale = lead / distance
  return [tool[0] + dx * scale, tool[1] + dy * scale, tool[2] + dz * scale]


def reference_step(reference, waypoint):
  """Returns where the tool point's reference (m, three floats) moves this control step:
  towards `waypoint` at REFERENCE_SPEED, or at the speed from which ACCELERATION stops it
  there, and onto it once it is nearer than a step. The servos then bring the tool point
  after it."""
  dx, dy, dz = (w - r for w, r in zip(waypoint, reference))
  distance = math.sqrt(dx * dx + dy * dy + dz * dz)
  step = min(REFERENCE_SPEED, math.sqrt(2.0 * ACCELERATION * distance)) * common.CONTROL_TIMESTEP
  if distance <= step:
    return [float(w) for w in waypoint]
  scale = step / distance
  return [reference[0] + dx * scale, reference[1] + dy * scale, reference[2] + dz * scale]


def face_normal(finger_axis, quaternion):
  """Returns the object's horizontal face normal (x, y) nearest the fingers' axis (x, y).

  Squeezing along it puts the pads flat on two opposite faces of the cube.
  """
  w, x, y, z = quaternion
  columns = ((1 - 2 * (y * y + z * z), 2 * (x * y + w * z)),
             (2 * (x * y - w * z), 1 - 2 * (x * x + z * z)))
  candidates = [(sign * cx, sign * cy) for cx, cy in columns for sign in (1.0, -1.0)]
  fx, fy = finger_axis
  best = max(candidates, key=lambda axis: axis[0] * fx + axis[1] * fy)
  norm = math.hypot(*best)
  return (best[0] / norm, best[1] / norm)


def turn_between(axis, target):
  """Returns the signed angle (rad) from the horizontal `axis` to `target`, both (x, y)."""
  return math.atan2(axis[0] * target[1] - axis[1] * target[0],
                    axis[0] * target[0] + axis[1] * target[1])


def turned_towards(axis, target, limit):
  """Returns the horizontal `axis` (x, y) turned towards `target` by at most `limit` rad."""
  angle = turn_between(axis, target)
  angle = max(-limit, min(limit, angle))
  cos, sin = math.cos(angle), math.sin(angle)
  return (cos * axis[0] - sin * axis[1], sin * axis[0] + cos * axis[1])


def radial_axis(position):
  """Returns the horizontal direction (x, y) from the base axis to `position`: the fingers'
  axis at the home pose, where the wrist sits mid-range (a finger axis held fixed in the
  world while the arm swings about its base winds the wrist towards its limits)."""
  x, y = position[0] - model.BASE_XY[0], position[1] - model.BASE_XY[1]
  norm = math.hypot(x, y)
  return (x / norm, y / norm)


class _JointDriver:
  """Turns a commanded tool position and finger axis into joint actions, through IK from the
  observed joint angles."""

  def __init__(self, actions, physics):
    self._actions = actions
    self._solver = ik.arm_solver(physics)
    self._lag = servo_lag(physics)

  def __call__(self, observation, waypoint, finger_axis, opening):
    tool = observation['end_effector_position'].tolist()
    position = lead_target(tool, observation['end_effector_velocity'].tolist(), waypoint,
                           self._lag)
    axis = None
    if finger_axis is not None:
      current = tuple(observation['finger_axis'].tolist())
      fx, fy = turned_towards(current, finger_axis, TURN_LEAD)
      axis = (fx, fy, 0.0)
    joints = observation['joint_positions'][:6]
    result = self._solver.solve(joints, position, model.TOP_DOWN_AXIS, axis)
    return self._actions.action_for(result.joint_positions, opening)


class _DeltaDriver:
  """Turns a commanded tool position and finger axis (None: along `radial_axis`) into
  Cartesian steps of the observed references."""

  def __init__(self, actions):
    self._actions = actions

  def __call__(self, observation, waypoint, finger_axis, opening):
    reference = observation['reference_position'].tolist()
    if finger_axis is None:
      finger_axis = radial_axis(waypoint)
    return self._actions.action_for(
        reference_step(reference, waypoint), finger_axis, opening, reference,
        tuple(observation['finger_reference'].tolist()))


def _driver(task, physics):
  if task.actions.mode == 'joint':
    return _JointDriver(task.actions, physics)
  return _DeltaDriver(task.actions)


class _Expert:
  """An expert bound to one environment: observes the task, decides, acts."""

  phases = ()

  def __init__(self, task, physics):
    self._task = task
    self._physics = physics
    self._drive = _driver(task, physics)
    self.phase = None

  def __call__(self, time_step=None):
    del time_step  # the expert observes the physics through the task
    return self.act(self._task.get_observation(self._physics))

  def act(self, observation):
    """Returns the action for `observation` (the task's observation dict)."""
    phase, waypoint, finger_axis, opening = self.decide(observation)
    self.phase = phase
    return self._drive(observation, waypoint, finger_axis, opening)

  def decide(self, observation):
    """Returns (phase, waypoint (m), finger axis (x, y) or None, finger opening (m))."""
    raise NotImplementedError


class PickPlaceExpert(_Expert):
  """Picks the object up, carries it over the goal, sets it down and lets go.

  Phases, each chosen from the observation: `approach` (over the object at the
  approach height, fingers open; for a friction grasp, turning the fingers onto
  the object's faces), `descend` (to the grasp point), `close` (once the tool has
  settled there), `reopen` (fingers that closed on nothing), `lift` (straight up
  to the carry height), `carry` (over the goal), `lower` (until the object
  rests where it should), `open` (let go), `retreat` (straight up).

  A plan with `move_to` positions is followed through them: a carry that passes some
  first rises as the plan's LIFT does and passes each in turn (`carry`), an approach
  that passes some first rises as the plan's RETREAT does (`retreat`) and passes each
  (`approach`); which it has passed follows from where the tool is
  (`expert_routes.route_target`), the route from the plan through the episode's start
  (`expert_routes.routes`).
  """

  phases = PICK_PLACE_PHASES

  def __init__(self, task, physics):
    super().__init__(task, physics)
    params = task.params
    self._half = physics.object_half_size()
    # A task of several placements shows which are done (`objects_placed`): the object whose
    # turn it is is the first not done, and its size is the task's to tell.
    halves = getattr(task, 'object_half_sizes', None)
    self._halves = None if halves is None else halves(physics)
    self._travel = task.actions.travel
    self._approach = params.approach_height
    self._grasp = params.grasp_height
    self._clearance = params.carry_height - params.grasp_height
    self._friction = params.grasp == 'friction'
    # An object lowered this near over the goal is let go: half the task's tolerance, or
    # nine tenths of it where the arm cannot bring it nearer (a reference out of reach).
    self._tolerance_xy = task.tolerance.xy
    self._place_xy = max(PLACED_XY, self._tolerance_xy / 2)
    self._routed = any(isinstance(primitive, plans.MoveTo) for primitive in task.plan)
    self._layout = self._routes = None

  def _route(self, index, carrying):
    """The carry (or approach) route of placement `index` in this episode (None: none)."""
    layout = self._task.start_layout
    if layout is not self._layout:
      self._layout = layout
      self._routes = expert_routes.routes(self._task.plan, self._task.params, layout,
                            self._task.start_tool)
    carries, approaches = self._routes
    return (carries if carrying else approaches)[index]

  def decide(self, observation):
    tool = observation['end_effector_position'].tolist()
    obj = observation['object_position'].tolist()
    to_goal = observation['object_to_goal'].tolist()
    half = self._half
    index = 0
    if self._halves is not None:
      index = int(sum(observation['objects_placed']))
      half = self._halves[index]
    desired = [obj[0] + to_goal[0], obj[1] + to_goal[1], obj[2] + to_goal[2] + half]
    opening = float(observation['finger_opening'][0])
    fingers = observation['joint_velocities'][6:8].tolist()
    speed = float(np.linalg.norm(observation['end_effector_velocity']))
    if self._friction:
      left, right = observation['finger_contacts'].tolist()
      held = left > 0.5 and right > 0.5
    else:
      held = observation['weld_active'][0] > 0.5
    off_x, off_y = desired[0] - obj[0], desired[1] - obj[1]
    off_goal = math.hypot(off_x, off_y)
    climb = desired[2] + self._clearance - obj[2]
    stalled = speed < SETTLED_SPEED  # a reference the arm cannot follow: near is near enough
    near = off_goal <= self._place_xy or (
        stalled and off_goal <= STALLED_PLACE * self._tolerance_xy)
    descending = (off_goal <= STILL_ALIGNED or near) and (climb > LOWERING or stalled)
    placed = near and abs(obj[2] - desired[2]) <= PLACED_HEIGHT
    open_width, closed = self._travel, 0.0
    if held:
      on_floor = obj[2] <= half + LIFTED
      squeezing = max(abs(v) for v in fingers) > FINGERS_STILL
      settled = speed < SETTLED_SPEED
      if self._friction and on_floor and squeezing and settled and off_goal > STILL_ALIGNED:
        return 'close', tool, None, max(0.0, opening - CLOSE_STEP)  # still squeezing
      if placed:
        return 'open', tool, None, open_width
      via = self._routed and expert_routes.route_target(self._route(index, True), tool)
      if via:
        return ('lift' if via[0] == plans.LIFT else 'carry'), via[1], None, closed
      if off_goal <= ALIGNED or descending:
        return 'lower', [t + d - o for t, d, o in zip(tool, desired, obj)], None, closed
      if climb > expert_routes.CARRY_SLACK:
        return 'lift', [tool[0], tool[1], tool[2] + climb], None, closed
      return 'carry', [tool[0] + off_x, tool[1] + off_y, tool[2] + climb], None, closed
    if placed:
      return 'retreat', [tool[0], tool[1], obj[2] + self._approach], None, open_width
    via = self._routed and expert_routes.route_target(self._route(index, False), tool)
    if via:
      return ('retreat' if via[0] == plans.RETREAT else 'approach'), via[1], None, open_width
    return self._pick(observation, tool, obj, opening)

  def _pick(self, observation, tool, obj, opening):
    """The phases before the grasp holds."""
    open_width = self._travel
    grasp = [obj[0], obj[1], obj[2] + self._grasp]
    axis = None
    turned = True
    if self._friction:
      current = self._finger_axis(observation)
      axis = face_normal(current, observation['object_orientation'].tolist())
      turned = abs(turn_between(current, axis)) <= TURN_ALIGNED
    to_grasp = math.dist(tool, grasp)
    hover = obj[2] + self._approach
    lowered = tool[2] < hover - expert_routes.CARRY_SLACK  # on the way down: small drifts are corrected
    off = math.hypot(tool[0] - obj[0], tool[1] - obj[1])
    over = off <= (STILL_ALIGNED if lowered else ALIGNED)
    if over and turned:
      closing = opening < OPEN_FRACTION * open_width and to_grasp <= CLOSING_REACH
      speed = float(np.linalg.norm(observation['end_effector_velocity']))
      if closing or (to_grasp <= AT_GRASP and speed < SETTLED_SPEED):
        if opening < CLOSED_FRACTION * open_width:
          return 'reopen', grasp, axis, open_width  # closed on nothing
        return 'close', grasp, axis, max(0.0, opening - CLOSE_STEP) if self._friction else 0.0
      if opening >= OPEN_FRACTION * open_width:
        return 'descend', grasp, axis, open_width
      return 'reopen', tool, axis, open_width
    if lowered and not over:
      return 'approach', [tool[0], tool[1], hover], axis, open_width  # up first
    return 'approach', [obj[0], obj[1], hover], axis, open_width

  def _finger_axis(self, observation):
    """The fingers' axis (x, y) the action mode turns: its reference, or the fingers' own."""
    if 'finger_reference' in observation:
      return tuple(observation['finger_reference'].tolist())
    return tuple(observation['finger_axis'].tolist())


class ReachExpert(_Expert):
  """Brings the tool point to the target and keeps it there."""

  phases = REACH_PHASES

  def decide(self, observation):
    return 'reach', observation['target_position'].tolist(), None, 0.0
