"""MJCF composers: small immutable values that each change the scene's model.

A composer is a frozen dataclass. Called on an `mjcf.RootElement` it edits the
element in place and returns it; it has a readable repr, compares by value, and
round-trips through plain JSON:

    scene = (resize_object(0.01), set_object_mass(0.05), set_joint_damping(2.0))
    root = compose(model.load_scene(), scene)
    assert from_dict(scene[1].to_dict()) == scene[1]
    # {'composer': 'set_object_mass', 'mass': 0.05}

Arguments are checked when a composer is made, so a bad value fails before
any model is built, with an error naming the composer and the argument. Two
composers that clash with each other (two `add_object`s of one name) are
caught when the scene is built, by an error giving MuJoCo's reason. Every
task takes a sequence of composers (or their dicts) as `scene=`, applied after
the task's own edits and before its feasibility and reachability checks.

Every composer declares the scene facts it sets (`Composer.changes`, names of
FACTS), and the object composers take `object=` (None: the scene's cube). A
value of a field named in `Composer.varies` may be a distribution
(`cx4_suite.distributions`: Uniform, LogUniform, Choice): the model is compiled
with its nominal value, every episode draws its own from the task's random, and
`update(editor)` writes a drawn composer into the compiled model the way the
compiler would have (see `cx4_suite.variation`). `register` makes a composer of
one's own a value like these: `from_dict`, sweeps and the command line's
composer calls find it.
"""

import dataclasses
import importlib.metadata
import itertools
import typing
from typing import Optional

import numpy as np

from cx4_suite import distributions
from cx4_suite import errors
from cx4_suite import model
from cx4_suite import validation

# The smallest cube the tasks are tested with; MuJoCo's own limit, where the mass and
# inertia fall below mjMINVAL, is a cube of about 0.2 mm half-size at the object's density.
MIN_OBJECT_HALF = 0.005  # m: a 1 cm cube
MAX_OBJECT_HALF = 0.05  # m: a 10 cm cube, the widest gap of the fully open gripper
MIN_OBJECT_MASS = 0.001  # kg
MAX_OBJECT_MASS = 5.0  # kg
MAX_ARM_KP = 50000.0  # N m/rad: beyond this the explicit servo spring destabilises the 2 ms step
MAX_FINGER_KP = 5000.0  # N/m
MAX_FRICTION = 5.0
MAX_TORSIONAL_FRICTION = 0.1  # m
MAX_ROLLING_FRICTION = 0.01  # m
MAX_DAMPING = 100.0  # N m s/rad (hinges) or N s/m (fingers)
MAX_FORCE_LIMIT = 1000.0  # N m
CONDIMS = (3, 4, 6)  # sliding; + torsional; + rolling friction
CONES = ('pyramidal', 'elliptic')
MAX_IMPRATIO = 100.0
WORKSPACE_HEIGHT_MAX = 1.0  # m, highest goal or obstacle centre a composer accepts
MIN_OBSTACLE_HALF = 0.001  # m
MAX_OBSTACLE_HALF = 0.5  # m
MAX_DENSITY = 20000.0  # kg/m^3, a little above tungsten's 19300
ADDED_OBJECT_SUFFIXES = model.ADDED_OBJECT_SUFFIXES
ADDED_OBJECT_RGBA = (0.85, 0.45, 0.15, 1.0)
ADDED_GOAL_RGBA = (0.3, 0.6, 0.3, 0.5)
OBSTACLE_RGBA = (0.45, 0.45, 0.5, 1.0)
# The model's custom texts that list what composers added: the physics finds them by these.
OBJECTS_TEXT = 'cx4_objects'  # the added objects' bodies
GOALS_TEXT = 'cx4_goals'  # the added goals' sites
OBSTACLES_TEXT = 'cx4_obstacles'  # the obstacles' geoms
STARTS_TEXT = 'cx4_starts'  # the object each object not on the floor starts on
ENTRY_POINTS = 'cx4_suite.composers'  # the entry-point group of installed packages' composers
# The scene facts a composer can set (`Composer.changes`): of an object (its `subject`), of a
# goal, of the robot, of the contacts, or an obstacle.
FACTS = ('object', 'object_xy', 'object_half', 'object_mass', 'object_friction', 'goal',
         'finger_travel', 'arm_kp', 'finger_kp', 'joint_damping', 'force_limits',
         'grasp_contacts', 'contact_solver', 'obstacle')

# The chapter's 21.5 composition.
CHAPTER_OBJECT_HALF = 0.0075  # m, a 1.5 cm cube
CHAPTER_OBJECT_XY = (0.18, 0.30)  # m
CHAPTER_FINGER_TRAVEL = 0.012  # m
CHAPTER_ARM_KP = 3200.0  # N m/rad, 21.6's conclusion

_COMPOSERS = {}  # name -> class, filled by `register`
# The installed packages' composers: whether they were read, and name -> reason of those that
# failed to load.
_ENTRY_POINTS = {'read': False, 'broken': {}}


def compose(root, composers):
  """Applies `composers` to `root` in order and returns the changed root."""
  for composer in composers:
    root = composer(root)
  return root


def from_dict(data):
  """Returns the composer that `data` (a `Composer.to_dict()` result) describes.

  A field's value may be a distribution's dict (`Distribution.to_dict()`), or a list
  holding some.

  Raises:
    UnknownNameError: for a composer name that does not exist.
    UnknownParameterError: for an argument the composer does not take.
    InvalidParameterError: for a malformed dict or a bad argument.
  """
  if not isinstance(data, dict) or not isinstance(data.get('composer'), str):
    raise errors.InvalidParameterError(
        f"a composer dict must be {{'composer': NAME, ...arguments}}, got {data!r}")
  name = data['composer']
  cls = factory(name)
  arguments = {key: _from_json(value) for key, value in data.items() if key != 'composer'}
  fields = [field.name for field in dataclasses.fields(cls)]
  unknown = sorted(set(arguments) - set(fields))
  if unknown:
    raise errors.UnknownParameterError(
        f'composer {name!r} has no argument {", ".join(map(repr, unknown))};'
        f' its arguments: {", ".join(fields)}')
  try:
    return cls(**arguments)
  except TypeError as missing:
    raise errors.InvalidParameterError(f'composer {name!r}: {missing}') from None


def _from_json(value):
  """Returns a field's JSON value with the distributions' dicts in it made distributions."""
  if distributions.is_dict(value):
    return distributions.from_dict(value)
  if isinstance(value, list):
    return [_from_json(entry) for entry in value]
  return value


def resolve(scene, name='scene'):
  """Returns `scene`, a sequence of composers or their dicts, as a tuple of composers.

  Raises:
    InvalidParameterError, UnknownNameError, UnknownParameterError: naming the
      entry (`scene[2]`) that is not a composer or describes a bad one.
  """
  if isinstance(scene, (str, bytes, dict)) or not isinstance(scene, typing.Sequence):
    raise errors.InvalidParameterError(
        f'{name} must be a list of composers or composer dicts, got {scene!r}')
  resolved = []
  for index, entry in enumerate(scene):
    if isinstance(entry, Composer):
      resolved.append(entry)
      continue
    if not isinstance(entry, dict):
      raise errors.InvalidParameterError(
          f'{name}[{index}] must be a composer or a composer dict, got {entry!r}')
    try:
      resolved.append(from_dict(entry))
    except errors.Cx4Error as error:
      raise type(error)(f'{name}[{index}]: {error}') from None
  return tuple(resolved)


def available():
  """Returns the names of every composer, sorted (installed packages' included)."""
  _load_entry_points()
  return sorted(_COMPOSERS)


def factory(name):
  """Returns the composer class of `name` (as in `to_dict()['composer']`).

  Raises:
    UnknownNameError: for a name that is not a composer's.
  """
  if name not in _COMPOSERS:
    _load_entry_points()
  if name in _ENTRY_POINTS['broken']:
    raise errors.UnknownNameError(_ENTRY_POINTS['broken'][name])
  if name not in _COMPOSERS:
    raise errors.UnknownNameError(
        f'composer {name!r} does not exist; available: {", ".join(sorted(_COMPOSERS))}')
  return _COMPOSERS[name]


def call_factory(name):
  """Returns what a composer call in a scene's text may name: a composer's class, or a
  distribution's (`Uniform`, `LogUniform`, `Choice`).

  Raises:
    UnknownNameError: for any other name, listing both.
  """
  if name in distributions.available():
    return distributions.factory(name)
  try:
    return factory(name)
  except errors.UnknownNameError:
    raise errors.UnknownNameError(
        f'composer {name!r} does not exist; available: {", ".join(available())}; and the'
        f' distributions {", ".join(distributions.available())}') from None


def register(cls):
  """Registers `cls`, a composer of one's own, under its `name`, and returns it (a decorator).

  The class is a frozen dataclass deriving from `Composer`, with a `name` that is an
  identifier; its fields are JSON values (numbers, strings, lists) or distributions in
  the fields it lists in `varies`. Registered, it round-trips through `from_dict`, so
  sweeps record it and their workers rebuild it (they import the module that registers
  it: keep it on PYTHONPATH), and the command line's composer calls take it. An installed
  package makes its composers known to every process through the entry-point group
  ENTRY_POINTS (`my_composer = my_package.scene:MyComposer`). Registering the same class
  again does nothing.

  Raises:
    InvalidParameterError: for a class that is not a frozen `Composer` dataclass, a name
      that is not an identifier, or one another composer has.
  """
  if not (isinstance(cls, type) and issubclass(cls, Composer) and dataclasses.is_dataclass(cls)
          and cls.__dataclass_params__.frozen):
    raise errors.InvalidParameterError(
        f'register takes a frozen dataclass deriving from composers.Composer, got {cls!r}')
  name = cls.name
  if not isinstance(name, str) or not name.isidentifier():
    raise errors.InvalidParameterError(
        f'composer {cls.__name__} must have a name that is an identifier, got {name!r}')
  if _COMPOSERS.get(name, cls) is not cls or name in distributions.available():
    raise errors.InvalidParameterError(
        f'composer name {name!r} is taken (by {_COMPOSERS.get(name, name)!r}): give'
        f' {cls.__name__} another')
  unknown = sorted(set(cls.changes) - set(FACTS))
  if unknown:
    raise errors.InvalidParameterError(
        f'composer {name!r} changes {", ".join(map(repr, unknown))}, which are no scene'
        f' facts; the facts: {", ".join(FACTS)}')
  _COMPOSERS[name] = cls
  return cls


def _load_entry_points():
  """Registers the composers installed packages list in ENTRY_POINTS, once a process; one that
  fails to load is kept with its reason, for `factory` to give when its name is asked for."""
  if _ENTRY_POINTS['read']:
    return
  _ENTRY_POINTS['read'] = True
  for entry_point in importlib.metadata.entry_points(group=ENTRY_POINTS):
    try:
      register(entry_point.load())
    except Exception as error:  # pylint: disable=broad-except
      _ENTRY_POINTS['broken'][entry_point.name] = (
          f'the composer entry point {entry_point.name} = {entry_point.value} does not load:'
          f' {type(error).__name__}: {error}')


@dataclasses.dataclass(frozen=True)
class Composer:
  """A validated MJCF edit: `composer(root)` changes `root` and returns it.

  A subclass checks its fields in `check` (which `__post_init__` calls), edits the
  MJCF root in `apply`, and, where its fields may vary (`varies`), writes a drawn value
  into a compiled physics in `update`.
  """

  name: typing.ClassVar[str] = ''
  # The scene facts it sets, names of FACTS: an error about one of them then names this
  # composer. An object's or a goal's facts are its `subject`'s.
  changes: typing.ClassVar[tuple] = ()
  # The fields whose values may be distributions (entries of a vector field may be).
  varies: typing.ClassVar[tuple] = ()
  # Fields left out of repr and to_dict at their default (added since records were first
  # written, so earlier records keep their form).
  quiet: typing.ClassVar[tuple] = ()

  def __post_init__(self):
    for field in dataclasses.fields(self):
      if field.name not in self.varies and _has_distribution(getattr(self, field.name)):
        raise errors.InvalidParameterError(
            f'{self.name} {field.name} cannot vary per episode (got'
            f' {getattr(self, field.name)!r}); its fields that can:'
            f' {", ".join(self.varies) or "none"}', parameter=f'{self.name} {field.name}')
    self.check()

  def check(self):
    """Checks the fields, storing their checked forms (`_check`)."""

  def __call__(self, root):
    self.nominal().apply(root)
    return root

  def __repr__(self):
    shown = [f'{field.name}={getattr(self, field.name)!r}' for field in self._shown_fields()]
    return f'{type(self).__name__}({", ".join(shown)})'

  def apply(self, root):
    """Edits `root` in place."""
    raise NotImplementedError

  def update(self, editor):
    """Writes this composer's (fixed) values of the fields of `varies` into a compiled model
    through `editor` (a `variation.ModelEditor`), as `apply` and the compiler would have made
    them; the editor then derives the rest."""
    raise NotImplementedError(f'{self.name} has no field that varies per episode')

  @property
  def subject(self):
    """The object or goal whose facts `changes` names (None: the scene's own)."""
    return getattr(self, 'object', None)

  @property
  def varying(self):
    """Whether a field holds a distribution."""
    return any(_has_distribution(getattr(self, field)) for field in self.varies)

  def nominal(self):
    """Returns this composer with every distribution at its nominal value."""
    return self._with(lambda distribution: distribution.nominal)

  def draw(self, random):
    """Returns (this composer with every distribution drawn with `random`, {label: value} of
    the values drawn, in the order of the fields); labels are `<field>` or `<field>[i]`."""
    drawn = {}

    def one(distribution, label):
      drawn[label] = distribution.draw(random)
      return drawn[label]
    return self._with(one, labelled=True), drawn

  def corners(self):
    """Returns (this composer, {label: value}) at every combination of its distributions'
    extremes, the values the load-time checks hold a scene to (itself alone, with no values,
    when nothing varies); labels as `draw`'s."""
    slots = self.distributions_in()
    if not slots:
      return [(self, {})]
    corners = []
    for values in itertools.product(*(slot[1].extremes for slot in slots)):
      chosen = dict(zip((label for label, _ in slots), values))
      corners.append((self._with(lambda _, label: chosen[label], labelled=True), chosen))
    return corners

  def distributions_in(self):
    """The (label, distribution) of each distribution in the fields, in order."""
    slots = []
    for field in self.varies:
      value = getattr(self, field)
      if distributions.drawn(value):
        slots.append((field, value))
      elif isinstance(value, tuple):
        slots += [(f'{field}[{i}]', entry) for i, entry in enumerate(value)
                  if distributions.drawn(entry)]
    return slots

  def _with(self, choose, labelled=False):
    """Returns this composer with each distribution replaced by `choose(distribution)` (or
    `choose(distribution, label)`)."""
    if not self.varying:
      return self
    values = {}
    for field in self.varies:
      value = getattr(self, field)
      pick = (lambda d, label: choose(d, label)) if labelled else (lambda d, _: choose(d))
      if distributions.drawn(value):
        values[field] = pick(value, field)
      elif isinstance(value, tuple):
        values[field] = tuple(pick(entry, f'{field}[{i}]') if distributions.drawn(entry)
                              else entry for i, entry in enumerate(value))
    return dataclasses.replace(self, **values)

  def to_dict(self):
    """Returns a JSON-ready dict naming the composer and its arguments."""
    return {'composer': self.name,
            **{field.name: _json_value(getattr(self, field.name))
               for field in self._shown_fields()}}

  def _shown_fields(self):
    return [field for field in dataclasses.fields(self)
            if field.name not in self.quiet or getattr(self, field.name) != field.default]

  def _check(self, field, check, *bounds, **options):
    """Stores the field's checked form, `check('<composer> <field>', value, *bounds,
    **options)` (of each extreme, for a distribution): the dataclass is frozen."""
    argument, value = self._argument(field), getattr(self, field)
    if distributions.drawn(value):
      self._set(field, value.checked(lambda extreme: check(argument, extreme, *bounds,
                                                           **options)))
    else:
      self._set(field, check(argument, value, *bounds, **options))

  def _set(self, field, value):
    """Stores the checked form of a field (the dataclass is frozen)."""
    object.__setattr__(self, field, value)

  def _argument(self, field):
    """Returns the name an error gives the argument: '<composer> <argument>'."""
    return f'{self.name} {field}'


def _has_distribution(value):
  """Whether `value` is a distribution or a tuple or list holding one."""
  return distributions.drawn(value) or (
      isinstance(value, (tuple, list)) and any(distributions.drawn(entry) for entry in value))


def _json_value(value):
  if isinstance(value, tuple):
    return [_json_value(entry) for entry in value]
  if distributions.drawn(value):
    return value.to_dict()
  return value


@register
@dataclasses.dataclass(frozen=True, repr=False)
class ResizeObject(Composer):
  """Sets an object cube's half-size (m), keeping its bottom where it starts (on the floor,
  or on what it rests on) and the cubes on top of it on top; `object` None is the scene's.

  With its density (no `set_object_mass`) its mass follows the new volume, and its inertia
  the new size, as the compiler derives them.
  """
  name: typing.ClassVar[str] = 'resize_object'
  changes: typing.ClassVar[tuple] = ('object_half', 'object_mass')
  varies: typing.ClassVar[tuple] = ('half_size',)
  quiet: typing.ClassVar[tuple] = ('object',)
  half_size: float
  object: Optional[str] = dataclasses.field(default=None, kw_only=True)

  def check(self):
    self._check('half_size', _object_half)
    _check_object_name(self)

  def apply(self, root):
    _object_element(root, self, 'geom').size = [self.half_size] * 3
    _seat(root)

  def update(self, editor):
    editor.resize_object(self.object, self.half_size)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class ShrinkObject(ResizeObject):
  """Makes an object cube smaller than the model's: half-size (m) up to its 0.02."""
  name: typing.ClassVar[str] = 'shrink_object'

  def check(self):
    self._check('half_size', _object_half, model.default_object_half())
    _check_object_name(self)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetObjectMass(Composer):
  """Sets an object's mass (kg), in place of the mass its density gives; its inertia is the
  cube's of that mass. `object` None is the scene's cube."""
  name: typing.ClassVar[str] = 'set_object_mass'
  changes: typing.ClassVar[tuple] = ('object_mass',)
  varies: typing.ClassVar[tuple] = ('mass',)
  quiet: typing.ClassVar[tuple] = ('object',)
  mass: float
  object: Optional[str] = dataclasses.field(default=None, kw_only=True)

  def check(self):
    self._check('mass', validation.number_in_range, MIN_OBJECT_MASS, MAX_OBJECT_MASS,
                low_inclusive=True)
    _check_object_name(self)

  def apply(self, root):
    _object_element(root, self, 'geom').mass = self.mass

  def update(self, editor):
    editor.set_object_mass(self.object, self.mass)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetObjectFriction(Composer):
  """Sets an object's sliding, torsional (m) and rolling (m) friction coefficients; `object`
  None is the scene's cube.

  MuJoCo gives a contact the larger friction of its two geoms, so against the finger
  pads (1.5 in pick_place_friction) an object friction below theirs changes nothing:
  lower the grasp's friction with the task's `friction=` (`set_grasp_contacts`, which
  sets the pads' and the object's), and this one for the object against the floor.
  """
  name: typing.ClassVar[str] = 'set_object_friction'
  changes: typing.ClassVar[tuple] = ('object_friction',)
  varies: typing.ClassVar[tuple] = ('sliding', 'torsional', 'rolling')
  quiet: typing.ClassVar[tuple] = ('object',)
  sliding: float
  torsional: float = model.OBJECT_FRICTION[1]
  rolling: float = model.OBJECT_FRICTION[2]
  object: Optional[str] = dataclasses.field(default=None, kw_only=True)

  def check(self):
    self._check('sliding', validation.positive, MAX_FRICTION)
    self._check('torsional', validation.number_in_range, 0.0, MAX_TORSIONAL_FRICTION, True)
    self._check('rolling', validation.number_in_range, 0.0, MAX_ROLLING_FRICTION, True)
    _check_object_name(self)

  def apply(self, root):
    _object_element(root, self, 'geom').friction = [self.sliding, self.torsional, self.rolling]

  def update(self, editor):
    editor.set_object_friction(self.object, (self.sliding, self.torsional, self.rolling))


@register
@dataclasses.dataclass(frozen=True, repr=False)
class LimitFingerTravel(Composer):
  """Limits each finger's travel (joint range and actuator ctrlrange) to [0, max_opening] m."""
  name: typing.ClassVar[str] = 'limit_finger_travel'
  changes: typing.ClassVar[tuple] = ('finger_travel',)
  max_opening: float

  def check(self):
    self._check('max_opening', validation.positive, model.finger_travel_max())

  def apply(self, root):
    for joint in model.FINGER_JOINTS:
      root.find('joint', joint).range = [0.0, self.max_opening]
    for actuator in model.FINGER_ACTUATORS:
      root.find('actuator', actuator).ctrlrange = [0.0, self.max_opening]


@dataclasses.dataclass(frozen=True, repr=False)
class _SetKp(Composer):
  """Sets the position gain kp, in (0, max_kp], of the servos `actuators`.

  MJCF's `kp` attribute sets both the gain and the matching bias term
  (gainprm[0] = kp, biasprm[1] = -kp), so the servo stays a true position servo.
  """
  actuators: typing.ClassVar[tuple] = ()
  max_kp: typing.ClassVar[float] = 0.0
  varies: typing.ClassVar[tuple] = ('kp',)
  kp: float

  def check(self):
    self._check('kp', validation.positive, self.max_kp)

  def apply(self, root):
    for actuator in self.actuators:
      root.find('actuator', actuator).kp = self.kp

  def update(self, editor):
    editor.set_servo_kp(self.actuators, self.kp)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetArmKp(_SetKp):
  """Sets the position gain kp (N m/rad) of all six arm servos."""
  name: typing.ClassVar[str] = 'set_arm_kp'
  changes: typing.ClassVar[tuple] = ('arm_kp',)
  actuators: typing.ClassVar[tuple] = model.ARM_ACTUATORS
  max_kp: typing.ClassVar[float] = MAX_ARM_KP


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetFingerKp(_SetKp):
  """Sets the position gain kp (N/m) of both finger servos: the squeeze force per m of
  commanded closing past the object."""
  name: typing.ClassVar[str] = 'set_finger_kp'
  changes: typing.ClassVar[tuple] = ('finger_kp',)
  actuators: typing.ClassVar[tuple] = model.FINGER_ACTUATORS
  max_kp: typing.ClassVar[float] = MAX_FINGER_KP


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetJointDamping(Composer):
  """Sets the damping of the named joints (default: the six arm joints).

  N m s/rad for the arm's hinges, N s/m for the fingers' slides.
  """
  name: typing.ClassVar[str] = 'set_joint_damping'
  changes: typing.ClassVar[tuple] = ('joint_damping',)
  varies: typing.ClassVar[tuple] = ('damping',)
  damping: float
  joints: tuple = model.ARM_JOINTS

  def check(self):
    self._check('damping', validation.number_in_range, 0.0, MAX_DAMPING, True)
    self._check('joints', _names, model.ARM_JOINTS + model.FINGER_JOINTS)

  def apply(self, root):
    for joint in self.joints:
      root.find('joint', joint).damping = self.damping

  def update(self, editor):
    editor.set_joint_damping(self.joints, self.damping)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetArmForceLimits(Composer):
  """Limits the torque (N m) of the named arm servos (default: all six) to [-limit, limit]."""
  name: typing.ClassVar[str] = 'set_arm_force_limits'
  changes: typing.ClassVar[tuple] = ('force_limits',)
  varies: typing.ClassVar[tuple] = ('limit',)
  limit: float
  actuators: tuple = model.ARM_ACTUATORS

  def check(self):
    self._check('limit', validation.positive, MAX_FORCE_LIMIT)
    self._check('actuators', _names, model.ARM_ACTUATORS)

  def apply(self, root):
    for name in self.actuators:
      actuator = root.find('actuator', name)
      actuator.forcelimited = True
      actuator.forcerange = [-self.limit, self.limit]

  def update(self, editor):
    editor.set_force_limits(self.actuators, self.limit)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetGraspContacts(Composer):
  """Sets sliding and torsional friction and condim of the finger pads and the object.

  Args:
    friction: sliding friction coefficient, in (0, 5].
    torsional_friction: torsional coefficient (m), in [0, 0.1]; it resists the
      object turning about the pads' normal, which condim 4 or 6 enables.
    condim: 3, 4 or 6.
  """
  name: typing.ClassVar[str] = 'set_grasp_contacts'
  changes: typing.ClassVar[tuple] = ('grasp_contacts', 'object_friction')
  varies: typing.ClassVar[tuple] = ('friction', 'torsional_friction')
  friction: float
  torsional_friction: float
  condim: int

  def check(self):
    self._check('friction', validation.positive, MAX_FRICTION)
    self._check('torsional_friction', validation.number_in_range, 0.0, MAX_TORSIONAL_FRICTION, True)
    self._set('condim', _condim(self._argument('condim'), self.condim))

  def apply(self, root):
    for geom in model.FINGER_GEOMS + (model.OBJECT_GEOM,):
      element = root.find('geom', geom)
      rolling = model.inherited_value(element, 'friction')[2]
      element.friction = [self.friction, self.torsional_friction, rolling]
      element.condim = self.condim

  def update(self, editor):
    editor.set_grasp_friction(self.friction, self.torsional_friction)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class SetContactSolver(Composer):
  """Sets the friction cone ('pyramidal' or 'elliptic') and impratio, in [1, 100].

  An elliptic cone with a high impratio (the ratio of frictional to normal
  constraint impedance) makes friction stiff enough that a squeezed object does
  not creep out of the grasp.
  """
  name: typing.ClassVar[str] = 'set_contact_solver'
  changes: typing.ClassVar[tuple] = ('contact_solver',)
  cone: str
  impratio: float

  def check(self):
    validation.choice(self._argument('cone'), self.cone, CONES)
    self._check('impratio', validation.number_in_range, 1.0, MAX_IMPRATIO, True)

  def apply(self, root):
    root.option.cone = self.cone
    root.option.impratio = self.impratio


@register
@dataclasses.dataclass(frozen=True, repr=False)
class PlaceObject(Composer):
  """Moves an object's start (`object` None: the scene's cube) to floor coordinates `xy` (m),
  or with `on` (and no xy) centred on top of that object; the cubes on top of it come along.

  The load-time checks refuse a start that overlaps anything.
  """
  name: typing.ClassVar[str] = 'place_object'
  changes: typing.ClassVar[tuple] = ('object_xy',)
  varies: typing.ClassVar[tuple] = ('xy',)
  quiet: typing.ClassVar[tuple] = ('object', 'on')
  xy: Optional[tuple] = None
  object: Optional[str] = dataclasses.field(default=None, kw_only=True)
  on: Optional[str] = dataclasses.field(default=None, kw_only=True)

  def check(self):
    _check_start(self)
    _check_object_name(self)

  def apply(self, root):
    body = _object_element(root, self, 'body')
    _set_start(root, body, model.object_parts(self.object).body, self.xy, self.on)

  def update(self, editor):
    editor.set_object_start(self.object, self.xy)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class PlaceGoal(Composer):
  """Moves the goal site to `xyz` (m), on or above the floor."""
  name: typing.ClassVar[str] = 'place_goal'
  changes: typing.ClassVar[tuple] = ('goal',)
  varies: typing.ClassVar[tuple] = ('xyz',)
  xyz: tuple

  def check(self):
    self._check('xyz', _over_floor)

  def apply(self, root):
    root.find('site', model.GOAL_SITE).pos = list(self.xyz)

  def update(self, editor):
    editor.set_goal_position(self.xyz)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class AddObject(Composer):
  """Adds a free cube, `body`, with a grasp weld of its own, starting on the floor at `xy`
  (m), or with `on` (and no xy) centred on top of another object.

  Its free joint is `<body>_joint`, its geom `<body>_geom`, its centre site
  `<body>_center` and its weld to the gripper `<body>_grasp` (off, made like the
  scene's `grasp`); the free joint follows every joint of the scene in qpos. The
  physics answers for it by name (`physics.object_position(body)`, `weld_active(body)`), and
  the object composers change it with `object=body`. `friction` is its (sliding,
  torsional, rolling) triple and `condim` its contacts'; they and `density` default to
  the scene object's.
  """
  name: typing.ClassVar[str] = 'add_object'
  changes: typing.ClassVar[tuple] = ('object', 'object_xy', 'object_half', 'object_mass',
                                     'object_friction')
  quiet: typing.ClassVar[tuple] = ('on',)
  body: str
  half_size: float
  xy: Optional[tuple] = None
  density: float = model.OBJECT_DENSITY
  rgba: tuple = ADDED_OBJECT_RGBA
  friction: tuple = model.OBJECT_FRICTION
  condim: int = model.OBJECT_CONDIM
  on: Optional[str] = dataclasses.field(default=None, kw_only=True)

  def check(self):
    _check_new_name(self._argument('body'), self.body, ADDED_OBJECT_SUFFIXES)
    self._check('half_size', _object_half)
    _check_start(self)
    self._check('density', validation.positive, MAX_DENSITY)
    self._check('rgba', _vector, 4, 0.0, 1.0)
    self._check('friction', _vector, 3, 0.0,
                [MAX_FRICTION, MAX_TORSIONAL_FRICTION, MAX_ROLLING_FRICTION])
    self._set('condim', _condim(self._argument('condim'), self.condim))

  @property
  def subject(self):
    return self.body

  def apply(self, root):
    parts = model.object_parts(self.body)
    body = root.worldbody.add('body', name=self.body, pos=[0.0, 0.0, self.half_size])
    body.add('freejoint', name=parts.joint)
    body.add('geom', name=parts.geom, type='box', size=[self.half_size] * 3,
             density=self.density, condim=self.condim, friction=list(self.friction),
             rgba=list(self.rgba))
    centre = root.find('site', model.OBJECT_SITE)
    body.add('site', name=parts.site, size=centre.size, group=centre.group)
    grasp = root.find('equality', model.WELD)
    root.equality.add('weld', name=parts.weld, body1=self.body, body2=grasp.body2,
                      active=False, solref=grasp.solref)
    _list(root, OBJECTS_TEXT, self.body)
    _set_start(root, body, self.body, self.xy, self.on)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class AddGoal(Composer):
  """Adds a visible goal site `site` at `xyz` (m), shaped as the scene's goal.

  The physics answers for it by name (`physics.goal_position(site)`); a task's
  plan names it (`plans.place(object, site)`).
  """
  name: typing.ClassVar[str] = 'add_goal'
  changes: typing.ClassVar[tuple] = ('goal',)
  varies: typing.ClassVar[tuple] = ('xyz',)
  site: str
  xyz: tuple
  rgba: tuple = ADDED_GOAL_RGBA

  def check(self):
    _check_new_name(self._argument('site'), self.site)
    self._check('xyz', _over_floor)
    self._check('rgba', _vector, 4, 0.0, 1.0)

  @property
  def subject(self):
    return self.site

  def apply(self, root):
    goal = root.find('site', model.GOAL_SITE)
    root.worldbody.add('site', name=self.site, pos=list(self.xyz), type=goal.type,
                       size=goal.size, rgba=list(self.rgba))
    _list(root, GOALS_TEXT, self.site)

  def update(self, editor):
    editor.set_goal_position(self.xyz, self.site)


@register
@dataclasses.dataclass(frozen=True, repr=False)
class AddObstacle(Composer):
  """Adds a static box geom `geom` of half-extents `half_size` (m) centred at `pos` (m).

  Its name joins the model's custom text OBSTACLES_TEXT, the list by which the
  physics knows its obstacles and the tasks judge them: refused at load where it
  overlaps the arm, the object, a goal or a planned path, and a contact with the
  robot or the object fails the episode (failure_reason `collision`).
  """
  name: typing.ClassVar[str] = 'add_obstacle'
  changes: typing.ClassVar[tuple] = ('obstacle',)
  geom: str
  half_size: tuple
  pos: tuple

  def check(self):
    _check_new_name(self._argument('geom'), self.geom)
    self._check('half_size', _vector, 3, MIN_OBSTACLE_HALF, MAX_OBSTACLE_HALF)
    self._check('pos', _over_floor)

  @property
  def subject(self):
    return self.geom

  def apply(self, root):
    root.worldbody.add('geom', name=self.geom, type='box', size=list(self.half_size),
                       pos=list(self.pos), rgba=list(OBSTACLE_RGBA))
    _list(root, OBSTACLES_TEXT, self.geom)


def _object_element(root, composer, kind):
  """Returns the 'body' or 'geom' element of `composer.object` (None: the scene's cube).

  Raises:
    InvalidParameterError: if the scene has no such object (add_object it first).
  """
  parts = model.object_parts(composer.object)
  element = root.find(kind, parts.body if kind == 'body' else parts.geom)
  if element is None or parts.body not in object_names(root):
    raise errors.InvalidParameterError(
        f'{composer!r}: the scene has no object {composer.object!r} (its objects:'
        f' {", ".join(object_names(root))}); add it with add_object before this composer',
        parameter=f'{composer.name} object', value=composer.object)
  return element


def object_names(root):
  """Returns the names of the free objects of the MJCF `root`, the scene's own first."""
  listed = root.find('text', OBJECTS_TEXT)
  return (model.OBJECT_BODY,) + (tuple(listed.data.split()) if listed is not None else ())


def _set_start(root, body, name, xy, on):
  """Records where object `name` starts (its body `body`): on the floor at `xy`, or on the
  object `on`; then seats every object (`_seat`)."""
  starts = _starts(root)
  starts.pop(name, None)
  if on is not None:
    if on not in object_names(root):
      raise errors.InvalidParameterError(
          f'object {name!r} cannot start on {on!r}: the scene has no such object (its'
          f' objects: {", ".join(object_names(root))})', parameter='on', value=on)
    starts[name] = on
  else:
    body.pos = [xy[0], xy[1], body.pos[2]]
  _write_starts(root, starts)
  _seat(root)


def _starts(root):
  listed = root.find('text', STARTS_TEXT)
  return model.parse_starts(listed.data) if listed is not None else {}


def _write_starts(root, starts):
  listed = root.find('text', STARTS_TEXT)
  text = model.format_starts(starts)
  if listed is None:
    if text:
      root.custom.add('text', name=STARTS_TEXT, data=text)
  else:
    listed.data = text or ' '


def _seat(root):
  """Puts every object's body where it starts (`model.seat`): on the floor, or on top of the
  object below.

  Raises:
    InvalidParameterError: for objects that rest on each other in a ring.
  """
  names = object_names(root)
  bodies = {name: root.find('body', name) for name in names}
  halves = {name: float(root.find('geom', model.object_parts(name).geom).size[0])
            for name in names}
  try:
    centres = model.seat({name: bodies[name].pos[:2] for name in names}, halves, _starts(root))
  except ValueError as ring:
    raise errors.InvalidParameterError(f'{ring}: a tower needs a bottom') from None
  for name, centre in centres.items():
    bodies[name].pos = [float(value) for value in centre]


def _check_start(composer):
  """Checks a start's `xy` and `on`: xy on the floor, or `on` another object instead."""
  argument = composer._argument  # pylint: disable=protected-access
  if composer.on is None:
    if composer.xy is None:
      raise validation.invalid(argument('xy'), 'must be 2 finite real numbers, or give on=',
                               composer.xy)
    composer._check('xy', _floor_xy)  # pylint: disable=protected-access
    return
  if not isinstance(composer.on, str) or not composer.on.isidentifier():
    raise validation.invalid(argument('on'), 'must be the name of an object in the scene',
                             composer.on)
  if composer.xy is not None:
    raise errors.InvalidParameterError(
        f'{composer.name} on={composer.on!r} sits the object centred on {composer.on!r}:'
        f' give no xy with it (got xy={composer.xy!r})', parameter=argument('on'),
        value=composer.on)


def _check_object_name(composer):
  """Checks `composer.object`: None (the scene's cube) or an identifier."""
  if composer.object is not None and (not isinstance(composer.object, str)
                                      or not composer.object.isidentifier()):
    raise validation.invalid(composer._argument('object'),  # pylint: disable=protected-access
                             'must be None (the scene\'s cube) or the name of an object',
                             composer.object)


def _list(root, text_name, name):
  """Appends `name` to the model's custom text `text_name`, making it if need be."""
  listed = root.find('text', text_name)
  if listed is None:
    root.custom.add('text', name=text_name, data=name)
  else:
    listed.data = f'{listed.data} {name}'


def _vector(argument, value, size, low, high):
  """Returns `value` as a tuple of `size` floats within [low, high] (see `validation.vector`);
  an entry may be a distribution, whose extremes each must lie within its bounds."""
  if not (isinstance(value, (tuple, list)) and any(map(distributions.drawn, value))):
    return tuple(float(entry) for entry in validation.vector(argument, value, size, low, high))
  if len(value) != size:
    raise validation.invalid(argument, f'must be {size} finite real numbers or distributions',
                             value)
  lows, highs = (np.broadcast_to(bound, (size,)).tolist() for bound in (low, high))
  checked = []
  for index, (entry, lo, hi) in enumerate(zip(value, lows, highs)):
    def check(number, index=index, lo=lo, hi=hi):
      return validation.number_in_range(f'{argument}[{index}]', number, lo, hi, True)
    checked.append(entry.checked(check) if distributions.drawn(entry) else check(entry))
  return tuple(checked)


def _object_half(argument, half_size, high=MAX_OBJECT_HALF):
  """Returns `half_size` (m) as a float if a cube of it is one the tasks take, up to `high`."""
  return validation.number_in_range(argument, half_size, MIN_OBJECT_HALF, high,
                                    low_inclusive=True)


def _floor_xy(argument, xy):
  """Returns `xy` as a tuple of floats if it is a point (m) on the floor."""
  extent = model.FLOOR_HALF_EXTENT
  return _vector(argument, xy, 2, -extent, extent)


def _over_floor(argument, xyz):
  """Returns `xyz` as a tuple of floats if it is a point (m) over the floor, up to
  WORKSPACE_HEIGHT_MAX."""
  extent = model.FLOOR_HALF_EXTENT
  return _vector(argument, xyz, 3, [-extent, -extent, 0.0], [extent, extent, WORKSPACE_HEIGHT_MAX])


def _condim(argument, condim):
  """Returns `condim` as an int if it is one of CONDIMS."""
  if not validation.is_real(condim) or condim not in CONDIMS:  # not a bool, nor 3+0j
    raise validation.invalid(argument, f'must be one of {", ".join(map(str, CONDIMS))}', condim)
  return int(condim)


def _names(argument, names, allowed):
  """Returns `names` as a tuple of distinct strings from `allowed`."""
  requirement = f'must be a non-empty list of distinct names from {", ".join(allowed)}'
  if isinstance(names, str) or not isinstance(names, typing.Sequence):
    raise validation.invalid(argument, requirement, names)
  names = tuple(names)
  if not names or len(set(names)) != len(names) or not all(n in allowed for n in names):
    raise validation.invalid(argument, requirement, list(names))
  return names


def _check_new_name(argument, name, suffixes=()):
  """Raises unless `name` is an identifier that, alone or with any of `suffixes`,
  names nothing in the scene yet."""
  requirement = 'must be an identifier that names nothing in the scene yet'
  if suffixes:
    requirement += f', even with any of {", ".join(suffixes)} appended'
  taken = model.scene_names()
  if (not isinstance(name, str) or not name.isidentifier()
      or any(name + suffix in taken for suffix in ('',) + suffixes)):
    raise validation.invalid(
        argument, f'{requirement} (not one of {", ".join(sorted(taken))})', name)


resize_object = ResizeObject
shrink_object = ShrinkObject
set_object_mass = SetObjectMass
set_object_friction = SetObjectFriction
limit_finger_travel = LimitFingerTravel
set_arm_kp = SetArmKp
set_finger_kp = SetFingerKp
set_joint_damping = SetJointDamping
set_arm_force_limits = SetArmForceLimits
set_grasp_contacts = SetGraspContacts
set_contact_solver = SetContactSolver
place_object = PlaceObject
place_goal = PlaceGoal
add_object = AddObject
add_goal = AddGoal
add_obstacle = AddObstacle


def chapter_pick_place():
  """The chapter's 21.5 setup: a 1.5 cm cube at (0.18, 0.30), 12 mm finger travel, kp 3200."""
  return (shrink_object(CHAPTER_OBJECT_HALF), place_object(CHAPTER_OBJECT_XY),
          limit_finger_travel(CHAPTER_FINGER_TRAVEL), set_arm_kp(CHAPTER_ARM_KP))
