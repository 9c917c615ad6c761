"""The primitives (`pick`, `place`, `move_to`, `retreat`, `wait`) and the `Plan` they join into.

Primitives and plans are frozen values with a readable repr; they compare by value
and round-trip through plain JSON (`Plan.to_dict`, `from_dict`), so a sweep can
record them. Each primitive names the object and goal it works on (None: the
scene's `target_object` and `goal_position`) and the machine's states it expands
into (`Primitive.states`).
"""

import dataclasses
import typing
from typing import Optional

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import validation
from cx4_suite.plans.states import (APPROACH, DESCEND, DONE, DWELL_A, DWELL_B, DWELL_C,
                                    DWELL_D, DWELL_E, DWELL_F, GRASP, LIFT, MOVE, MOVE_TO,
                                    PLACE, RELEASE, RETREAT, WAIT)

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


def pick_and_place(obj=None, goal=None):
  """Returns the chapter's plan: pick `obj` and place it on `goal` (None: the defaults)."""
  return Plan((Pick(obj), Place(obj, goal)))
