"""Plans: what the scripted machine does, as values made of primitives.

A plan is a sequence of primitives joined with `+`:

    plan = pick('red') + place('red', 'bin_a') + retreat() + pick('blue') + place('blue', 'bin_b')

Each primitive names the object and goal it works on (None: the scene's
`target_object` and `goal_position`), and expands into the states the machine
runs (`Primitive.states`): `pick` then `place` of one object are the chapter's
fourteen states (DONE ends every plan). Like composers, primitives and plans
are frozen values with a readable repr; they compare by value and round-trip
through plain JSON (`Plan.to_dict`, `from_dict`), so a sweep can record them.

The plan's geometry and timing live here once: `motion_target` (where the tool
goes at the end of each motion), `segment` (how a motion is timed) and
`state_steps` (how long every other state lasts). The machine (`fsm.Machine`)
runs them on the physics; `waypoints` and `planned_steps` run them on a layout
of the scene (where each object starts and each goal lies), so the load-time
checks judge every leg's reach, clearance and time by what the machine will do.
"""

import dataclasses
import typing
from typing import NamedTuple, Optional

import numpy as np

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import motion
from cx4_suite import validation

APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT = (
    'APPROACH', 'DWELL_A', 'DESCEND', 'DWELL_B', 'GRASP', 'DWELL_C', 'LIFT')
DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE, DONE = (
    'DWELL_D', 'MOVE', 'DWELL_E', 'PLACE', 'DWELL_F', 'RELEASE', 'DONE')
MOVE_TO, RETREAT, WAIT = 'MOVE_TO', 'RETREAT', 'WAIT'
MOTIONS = (APPROACH, DESCEND, LIFT, MOVE, PLACE, MOVE_TO, RETREAT)
DWELLS = (DWELL_A, DWELL_B, DWELL_C, DWELL_D, DWELL_E, DWELL_F)
UP = np.array([0.0, 0.0, 1.0])
MAX_WAIT = 60.0  # s a `wait` may last
AT_REST_SPEED = 0.01  # m/s: an object slower than this is at rest (`wait(until='at_rest')`)
# What a `wait` can wait for, besides time.
CONDITIONS = {'at_rest': 'the object slower than AT_REST_SPEED'}

_PRIMITIVES = {}  # name -> class, filled by @_register


def _register(cls):
  _PRIMITIVES[cls.name] = cls
  return cls


def object_name(name):
  """Returns the scene object a primitive's `name` means (None: the default object)."""
  return model.OBJECT_BODY if name is None else name


def goal_name(name):
  """Returns the goal site a primitive's `name` means (None: the default goal)."""
  return model.GOAL_SITE if name is None else name


@dataclasses.dataclass(frozen=True)
class Primitive:
  """One piece of a plan; `a + b` joins pieces into a `Plan`."""

  name: typing.ClassVar[str] = ''
  states: typing.ClassVar[tuple] = ()  # the machine's states, in order

  def __add__(self, other):
    if isinstance(other, Primitive):
      return Plan((self, other))
    if isinstance(other, Plan):
      return Plan((self,) + other.primitives)
    return NotImplemented

  def __repr__(self):
    arguments = [f'{field.name}={getattr(self, field.name)!r}' for field in dataclasses.fields(self)
                 if getattr(self, field.name) != field.default]
    return f'{self.name}({", ".join(arguments)})'

  def to_dict(self):
    """Returns a JSON-ready dict naming the primitive and its arguments."""
    return {'primitive': self.name,
            **{field.name: (list(value) if isinstance(value, tuple) else value)
               for field in dataclasses.fields(self)
               for value in (getattr(self, field.name),)}}

  def _name_check(self, field):
    value = getattr(self, field)
    if value is not None and (not isinstance(value, str) or not value.isidentifier()):
      raise validation.invalid(f'{self.name} {field}', 'must be None or a name in the scene',
                               value)


@_register
@dataclasses.dataclass(frozen=True, repr=False)
class Pick(Primitive):
  """Approach `object` from above, descend, close the grasp on it and lift it."""
  name: typing.ClassVar[str] = 'pick'
  states: typing.ClassVar[tuple] = (APPROACH, DWELL_A, DESCEND, DWELL_B, GRASP, DWELL_C, LIFT)
  object: Optional[str] = None

  def __post_init__(self):
    self._name_check('object')


@_register
@dataclasses.dataclass(frozen=True, repr=False)
class Place(Primitive):
  """Carry the held `object` over its target, lower it until it rests there, let go.

  The target is the goal site `goal`, or with `on` the top face of that object
  (wherever it lies when the carry starts); None for both is the default goal.
  """
  name: typing.ClassVar[str] = 'place'
  states: typing.ClassVar[tuple] = (DWELL_D, MOVE, DWELL_E, PLACE, DWELL_F, RELEASE)
  object: Optional[str] = None
  goal: Optional[str] = None
  on: Optional[str] = None

  def __post_init__(self):
    for field in ('object', 'goal', 'on'):
      self._name_check(field)
    if self.goal is not None and self.on is not None:
      raise errors.InvalidParameterError(
          f'place takes a goal or an object to set {self.object!r} on, not both: got'
          f' goal={self.goal!r}, on={self.on!r}')
    if self.on is not None and object_name(self.on) == object_name(self.object):
      raise errors.InvalidParameterError(f'place cannot set {self.on!r} on itself')


@_register
@dataclasses.dataclass(frozen=True, repr=False)
class MoveTo(Primitive):
  """Move the tool point in a straight line to `position` (m), carrying what it holds."""
  name: typing.ClassVar[str] = 'move_to'
  states: typing.ClassVar[tuple] = (MOVE_TO,)
  position: tuple = ()

  def __post_init__(self):
    extent = model.FLOOR_HALF_EXTENT
    object.__setattr__(self, 'position', tuple(float(v) for v in validation.vector(
        'move_to position', self.position, 3, [-extent, -extent, 0.0], [extent, extent, 1.0])))


@_register
@dataclasses.dataclass(frozen=True, repr=False)
class Retreat(Primitive):
  """Raise the tool point straight up by `height` (m; None: the approach height)."""
  name: typing.ClassVar[str] = 'retreat'
  states: typing.ClassVar[tuple] = (RETREAT,)
  height: Optional[float] = None

  def __post_init__(self):
    if self.height is not None:
      object.__setattr__(self, 'height', validation.positive('retreat height', self.height, 0.5))


@_register
@dataclasses.dataclass(frozen=True, repr=False)
class Wait(Primitive):
  """Hold still for `seconds` (a whole number of control steps), or until a condition holds.

  With `until` (a name of CONDITIONS) the wait ends at the first step the condition
  holds for `object` (None: the scene's object), and `seconds` is how long it may take:
  past it the episode fails (failure_reason `wait_timeout`).
  """
  name: typing.ClassVar[str] = 'wait'
  states: typing.ClassVar[tuple] = (WAIT,)
  seconds: float = 0.0
  until: Optional[str] = None
  object: Optional[str] = None

  def __post_init__(self):
    object.__setattr__(self, 'seconds', validation.number_in_range(
        'wait seconds', self.seconds, 0.0, MAX_WAIT, True))
    if self.until is not None:
      validation.choice('wait until', self.until, tuple(CONDITIONS))
      if not self.seconds:
        raise validation.invalid('wait seconds', f'must be above 0 with until={self.until!r}:'
                                 ' it is how long the condition may take', self.seconds)
    elif self.object is not None:
      raise errors.InvalidParameterError(
          f'wait object={self.object!r} names whose condition to wait for: give until too')
    self._name_check('object')


pick = Pick
place = Place
move_to = MoveTo
retreat = Retreat
wait = Wait


@dataclasses.dataclass(frozen=True)
class Plan:
  """Primitives run one after another; DONE follows the last."""
  primitives: tuple

  def __post_init__(self):
    if not isinstance(self.primitives, (list, tuple)):
      raise validation.invalid('plan', 'must be made of a list or tuple of primitives (or'
                                       ' joined with +: pick() + place())', self.primitives)
    primitives = tuple(self.primitives)
    for entry in primitives:
      if not isinstance(entry, Primitive):
        raise errors.InvalidParameterError(
            f'a plan is made of primitives ({", ".join(sorted(_PRIMITIVES))}), got {entry!r}')
    object.__setattr__(self, 'primitives', primitives)
    _check_holding(primitives)

  def __add__(self, other):
    if isinstance(other, Primitive):
      return Plan(self.primitives + (other,))
    if not isinstance(other, Plan):
      return NotImplemented
    return Plan(self.primitives + other.primitives)

  def __iter__(self):
    return iter(self.primitives)

  def __len__(self):
    return len(self.primitives)

  def __repr__(self):
    return ' + '.join(map(repr, self.primitives)) or 'Plan(())'

  @property
  def states(self):
    """The machine's states of the plan, in order, DONE last."""
    return tuple(state for primitive in self.primitives for state in primitive.states) + (DONE,)

  @property
  def placements(self):
    """(object, goal or None, object it goes on or None) of each `place`, resolved names."""
    return tuple((object_name(p.object), None if p.on else goal_name(p.goal),
                  None if p.on is None else object_name(p.on))
                 for p in self.primitives if isinstance(p, Place))

  def objects(self):
    """The objects the plan picks, each once, in order."""
    return tuple(dict.fromkeys(object_name(p.object) for p in self.primitives
                               if isinstance(p, Pick)))

  def goals(self):
    """The goal sites the plan places on, each once, in order."""
    return tuple(dict.fromkeys(goal for _, goal, _ in self.placements if goal is not None))

  def to_dict(self):
    """Returns the plan as a JSON-ready list of primitive dicts."""
    return [primitive.to_dict() for primitive in self.primitives]


def _check_holding(primitives):
  """Refuses a plan that picks while holding, or places what it does not hold."""
  held = None
  for index, primitive in enumerate(primitives):
    if isinstance(primitive, Pick):
      if held is not None:
        raise errors.InvalidParameterError(
            f'plan step {index} ({primitive!r}) picks while {held!r} is still held: place it'
            ' first')
      held = object_name(primitive.object)
    elif isinstance(primitive, Place):
      if held != object_name(primitive.object):
        raise errors.InvalidParameterError(
            f'plan step {index} ({primitive!r}) places {object_name(primitive.object)!r},'
            f' but the gripper holds {held!r} there: pick it first')
      held = None


def from_dict(data):
  """Returns the plan `data` describes: a `Plan.to_dict()` list (or one primitive's dict).

  Raises:
    InvalidParameterError: for anything else (a list of primitives, not dicts, is
      refused with the advice to join them with +), naming the entry and what a
      primitive dict must be.
  """
  entries = [data] if isinstance(data, dict) else data
  if not isinstance(entries, (list, tuple)):
    raise validation.invalid('plan', 'must be a Plan (pick() + place()) or its to_dict() list'
                                     ' of primitive dicts', data)
  if entries and all(isinstance(entry, Primitive) for entry in entries):
    raise validation.invalid('plan', 'must be a Plan: join primitives with + (pick() + place())'
                                     ' or pass Plan((...)), not a list of them', data)
  primitives = []
  for index, entry in enumerate(entries):
    if not isinstance(entry, dict) or not isinstance(entry.get('primitive'), str) or (
        entry['primitive'] not in _PRIMITIVES):
      names = ', '.join(sorted(_PRIMITIVES))
      raise validation.invalid(f'plan[{index}]', 'must be a primitive dict {"primitive": NAME,'
                                                 f' ...}} with NAME one of {names}', entry)
    kind = _PRIMITIVES[entry['primitive']]
    arguments = {key: value for key, value in entry.items() if key != 'primitive'}
    fields = [field.name for field in dataclasses.fields(kind)]
    if any(key not in fields for key in arguments):
      raise validation.invalid(f'plan[{index}]', f'must give {kind.name} no arguments but'
                                                 f' {", ".join(fields) or "none"}', entry)
    primitives.append(kind(**arguments))
  return Plan(tuple(primitives))


def check_in_scene(plan, objects, goals, starts, control_timestep):
  """Refuses a plan that cannot run in a scene, naming the step (and the step it clashes
  with): an object or goal the scene lacks, a wait that is not a whole number of control
  steps, two placements on one goal, an object placed twice, a pick of an object from
  under another (so a placement `on` an object comes after that object is where it stays).

  Args:
    plan: the `Plan`.
    objects, goals: the names of the scene's objects and goals.
    starts: {object: the object it starts on} of the objects that start on others.
    control_timestep: s.

  Raises:
    UnknownNameError: for a name the scene lacks.
    InvalidParameterError: for the rest.
  """
  resting_on = dict(starts)
  set_on = {}  # object -> the step that set another object on it
  filled, placed = {}, {}  # goal -> step placing on it; object -> step placing it
  for index, primitive in enumerate(plan):
    step = f'plan step {index} ({primitive!r})'
    _check_names(step, primitive, objects, goals)
    if isinstance(primitive, Wait):
      _check_wait(step, primitive, control_timestep)
    elif isinstance(primitive, Pick):
      name = object_name(primitive.object)
      for upper, below in resting_on.items():
        if below == name:
          since = set_on.get(upper)
          how = 'where it starts' if since is None else f'set on it in plan step {since}'
          raise errors.InvalidParameterError(
              f'{step} picks {name!r} from under {upper!r} ({how}): move {upper!r} off first,'
              f' or set it on {name!r} once {name!r} is where it stays')
      resting_on.pop(name, None)
    elif isinstance(primitive, Place):
      name = object_name(primitive.object)
      if name in placed:
        raise errors.InvalidParameterError(
            f'{step} places {name!r} again, after plan step {placed[name]}: success needs'
            ' every placement to hold at the end, and one object rests in one place')
      placed[name] = index
      if primitive.on is None:
        goal = goal_name(primitive.goal)
        if goal in filled:
          raise errors.InvalidParameterError(
              f'{step} places on goal {goal!r}, which plan step {filled[goal]} fills already:'
              ' give each placement a goal of its own (add_goal)')
        filled[goal] = index
      else:
        resting_on[name] = object_name(primitive.on)
        set_on[name] = index


def _check_names(step, primitive, objects, goals):
  """Refuses a primitive naming an object or a goal the scene lacks (a wait without `until`
  names none)."""
  fields = [field for field in ('object', 'on') if hasattr(primitive, field)]
  if isinstance(primitive, Wait) and primitive.until is None:
    fields = []
  for field in fields:
    if field == 'on' and primitive.on is None:
      continue
    name = object_name(getattr(primitive, field))
    if name not in objects:
      raise errors.UnknownNameError(
          f'{step} names object {name!r}, which the scene lacks; its objects:'
          f' {", ".join(objects)} (add one with add_object)')
  if isinstance(primitive, Place) and primitive.on is None:
    goal = goal_name(primitive.goal)
    if goal not in goals:
      raise errors.UnknownNameError(
          f'{step} names goal {goal!r}, which the scene lacks; its goals: {", ".join(goals)}'
          ' (add one with add_goal)')


def _check_wait(step, primitive, control_timestep):
  """Refuses a wait that is not a whole number of control steps (one at least, with `until`)."""
  try:
    validation.duration('wait seconds', primitive.seconds, control_timestep, MAX_WAIT,
                        allow_zero=primitive.until is None)
  except errors.InvalidParameterError as error:
    raise errors.InvalidParameterError(f'{step}: {error}', parameter='wait seconds',
                                       value=primitive.seconds) from None


def pick_and_place(obj=None, goal=None):
  """Returns the chapter's plan: pick `obj` and place it on `goal` (None: the defaults)."""
  return Plan((Pick(obj), Place(obj, goal)))


class Layout(NamedTuple):
  """Where a plan's things are before it runs: each object's centre and half-size, each goal.

  It answers the scene questions the plan's geometry asks (`motion_target`) by the
  names the physics answers them, so the load-time checks walk a plan through a
  layout by the same geometry as the machine walks it through the physics.
  """
  objects: dict  # name -> (centre (3,), half-size), m
  goals: dict  # name -> position (3,), m

  def object_position(self, name=None):
    """Returns object `name`'s centre (m; None: the default object)."""
    return np.asarray(self.objects[object_name(name)][0], dtype=float)

  def object_half_size(self, name=None):
    """Returns object `name`'s half-size (m)."""
    return self.objects[object_name(name)][1]

  def goal_position(self, name=None):
    """Returns goal `name`'s position (m; None: the default goal)."""
    return np.asarray(self.goals[goal_name(name)], dtype=float)


def layout(physics, plan):
  """Returns the `Layout` of the objects and goals `plan` uses, read from `physics`."""
  names = set(plan.objects()) | {on for _, _, on in plan.placements if on is not None}
  objects = {name: (physics.object_position(name), physics.object_half_size(name))
             for name in names}
  return Layout(objects, {name: physics.goal_position(name) for name in plan.goals()})


def motion_target(state, primitive, params, scene, tool, grasp_offset):
  """Returns where the tool point should be at the end of motion `state` of `primitive` (m).

  Args:
    state: a name of MOTIONS.
    primitive: the primitive whose state it is.
    params: the `fsm.PickPlaceParams` of the heights.
    scene: where the objects and goals are when the motion starts: the physics (the
      machine's), or a `Layout` (the load-time checks'); both answer `object_position`,
      `object_half_size` and `goal_position` by name.
    tool: the tool point where the motion starts (m).
    grasp_offset: the tool point less the held object's centre (m), for PLACE: the
      machine's is measured when the grasp closes, a plan's is `planned_grasp_offset`.
  """
  if state == APPROACH:
    return scene.object_position(primitive.object) + params.approach_height * UP
  if state == DESCEND:
    return scene.object_position(primitive.object) + params.grasp_height * UP
  if state == LIFT:
    return tool + params.lift_height * UP
  if state == MOVE:
    return place_target(primitive, scene) + params.carry_height * UP
  if state == PLACE:  # lower the object until its bottom face reaches the target's height
    object_half = scene.object_half_size(primitive.object)
    return place_target(primitive, scene) + object_half * UP + grasp_offset
  if state == MOVE_TO:
    return np.array(primitive.position)
  height = params.approach_height if primitive.height is None else primitive.height
  return tool + height * UP  # RETREAT


def place_target(primitive, scene):
  """Returns where `primitive` (a `Place`) sets its object's bottom (m) in `scene` (a physics
  or a `Layout`): its goal, or the top face of the object it goes on."""
  if primitive.on is None:
    return scene.goal_position(primitive.goal)
  return scene.object_position(primitive.on) + scene.object_half_size(primitive.on) * UP


def planned_grasp_offset(params):
  """The grasp offset a plan is walked with: `grasp_height` straight up (m)."""
  return params.grasp_height * UP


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


class Waypoint(NamedTuple):
  """The end of one motion of a plan."""
  state: str
  point: np.ndarray  # m, the tool point there
  carried: Optional[str]  # the object carried through the motion, or None
  primitive: Primitive


def waypoints(plan, params, where):
  """Returns the `Waypoint`s of `plan` run through `where` (a `Layout`), in order.

  Each motion's end is `motion_target`'s, as the machine computes it, from the end of
  the motion before; the grasp offset is the planned one (`planned_grasp_offset`), and
  a placed object is taken to rest centred on its target from its release on.
  """
  offset = planned_grasp_offset(params)
  tool, held, points = None, None, []
  for primitive in plan:
    for state in primitive.states:
      if state in MOTIONS:
        tool = motion_target(state, primitive, params, where, tool, offset)
        points.append(Waypoint(state, tool, held, primitive))
      elif state == GRASP:
        held = object_name(primitive.object)
      elif state == RELEASE:
        resting = place_target(primitive, where) + where.object_half_size(held) * UP
        where = where._replace(objects={**where.objects,
                                        held: (resting, where.object_half_size(held))})
        held = None
  return points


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
