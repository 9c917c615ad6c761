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
"""

import dataclasses
import typing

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
# An added object's free joint, geom, centre site and grasp weld: its body's name and these.
ADDED_OBJECT_SUFFIXES = ('_joint', '_geom', '_center', '_grasp')
ADDED_OBJECT_RGBA = (0.85, 0.45, 0.15, 1.0)
ADDED_GOAL_RGBA = (0.3, 0.6, 0.3, 0.5)
OBSTACLE_RGBA = (0.45, 0.45, 0.5, 1.0)
# The model's custom texts that list what composers added: the physics finds them by these.
OBJECTS_TEXT = 'cx4_objects'  # the added objects' bodies
GOALS_TEXT = 'cx4_goals'  # the added goals' sites
OBSTACLES_TEXT = 'cx4_obstacles'  # the obstacles' geoms

# The chapter's 21.5 composition.
CHAPTER_OBJECT_HALF = 0.0075  # m, a 1.5 cm cube
CHAPTER_OBJECT_XY = (0.18, 0.30)  # m
CHAPTER_FINGER_TRAVEL = 0.012  # m
CHAPTER_ARM_KP = 3200.0  # N m/rad, 21.6's conclusion

_COMPOSERS = {}  # name -> class, filled by @_register


def compose(root, composers):
  """Applies `composers` to `root` in order and returns the changed root."""
  for composer in composers:
    root = composer(root)
  return root


def from_dict(data):
  """Returns the composer that `data` (a `Composer.to_dict()` result) describes.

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
  arguments = {key: value for key, value in data.items() if key != 'composer'}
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
  """Returns the names of every composer, sorted."""
  return sorted(_COMPOSERS)


def factory(name):
  """Returns the composer class of `name` (as in `to_dict()['composer']`).

  Raises:
    UnknownNameError: for a name that is not a composer's.
  """
  if name not in _COMPOSERS:
    raise errors.UnknownNameError(
        f'composer {name!r} does not exist; available: {", ".join(sorted(_COMPOSERS))}')
  return _COMPOSERS[name]


def _register(cls):
  _COMPOSERS[cls.name] = cls
  return cls


@dataclasses.dataclass(frozen=True)
class Composer:
  """A validated MJCF edit: `composer(root)` changes `root` and returns it."""

  name: typing.ClassVar[str] = ''
  # The scene facts it sets, as the load-time checks name them (`tasks.checks.Origins`'
  # fields): an error about one of them then names this composer.
  changes: typing.ClassVar[tuple] = ()

  def __call__(self, root):
    self.apply(root)
    return root

  def apply(self, root):
    """Edits `root` in place."""
    raise NotImplementedError

  def to_dict(self):
    """Returns a JSON-ready dict naming the composer and its arguments."""
    return {'composer': self.name,
            **{field.name: _json_value(getattr(self, field.name))
               for field in dataclasses.fields(self)}}

  def _check(self, field, check, *bounds, **options):
    """Stores the field's checked form, `check('<composer> <field>', value, *bounds,
    **options)`: the dataclass is frozen."""
    self._set(field, check(self._argument(field), getattr(self, field), *bounds, **options))

  def _set(self, field, value):
    """Stores the checked form of a field (the dataclass is frozen)."""
    object.__setattr__(self, field, value)

  def _argument(self, field):
    """Returns the name an error gives the argument: '<composer> <argument>'."""
    return f'{self.name} {field}'


def _json_value(value):
  if isinstance(value, tuple):
    return [_json_value(entry) for entry in value]
  return value


@_register
@dataclasses.dataclass(frozen=True)
class ResizeObject(Composer):
  """Sets the object cube's half-size (m), keeping it resting on the floor."""
  name: typing.ClassVar[str] = 'resize_object'
  changes: typing.ClassVar[tuple] = ('object_half',)
  half_size: float

  def __post_init__(self):
    self._check('half_size', _object_half)

  def apply(self, root):
    root.find('geom', model.OBJECT_GEOM).size = [self.half_size] * 3
    body = root.find('body', model.OBJECT_BODY)
    body.pos = [body.pos[0], body.pos[1], self.half_size]


@_register
@dataclasses.dataclass(frozen=True)
class ShrinkObject(ResizeObject):
  """Makes the object cube smaller than the model's: half-size (m) up to its 0.02."""
  name: typing.ClassVar[str] = 'shrink_object'

  def __post_init__(self):
    self._check('half_size', _object_half, model.default_object_half())


@_register
@dataclasses.dataclass(frozen=True)
class SetObjectMass(Composer):
  """Sets the object's mass (kg), in place of the mass its density gives."""
  name: typing.ClassVar[str] = 'set_object_mass'
  mass: float

  def __post_init__(self):
    self._check('mass', validation.number_in_range, MIN_OBJECT_MASS, MAX_OBJECT_MASS,
                low_inclusive=True)

  def apply(self, root):
    root.find('geom', model.OBJECT_GEOM).mass = self.mass


@_register
@dataclasses.dataclass(frozen=True)
class SetObjectFriction(Composer):
  """Sets the object's sliding, torsional (m) and rolling (m) friction coefficients.

  MuJoCo gives a contact the larger friction of its two geoms, so against the finger
  pads (1.5 in pick_place_friction) an object friction below theirs changes nothing:
  lower the grasp's friction with the task's `friction=` (`set_grasp_contacts`, which
  sets the pads' and the object's), and this one for the object against the floor.
  """
  name: typing.ClassVar[str] = 'set_object_friction'
  sliding: float
  torsional: float = model.OBJECT_FRICTION[1]
  rolling: float = model.OBJECT_FRICTION[2]

  def __post_init__(self):
    self._check('sliding', validation.positive, MAX_FRICTION)
    self._check('torsional', validation.number_in_range, 0.0, MAX_TORSIONAL_FRICTION, True)
    self._check('rolling', validation.number_in_range, 0.0, MAX_ROLLING_FRICTION, True)

  def apply(self, root):
    root.find('geom', model.OBJECT_GEOM).friction = [self.sliding, self.torsional, self.rolling]


@_register
@dataclasses.dataclass(frozen=True)
class LimitFingerTravel(Composer):
  """Limits each finger's travel (joint range and actuator ctrlrange) to [0, max_opening] m."""
  name: typing.ClassVar[str] = 'limit_finger_travel'
  changes: typing.ClassVar[tuple] = ('finger_travel',)
  max_opening: float

  def __post_init__(self):
    self._check('max_opening', validation.positive, model.finger_travel_max())

  def apply(self, root):
    for joint in model.FINGER_JOINTS:
      root.find('joint', joint).range = [0.0, self.max_opening]
    for actuator in model.FINGER_ACTUATORS:
      root.find('actuator', actuator).ctrlrange = [0.0, self.max_opening]


@dataclasses.dataclass(frozen=True)
class _SetKp(Composer):
  """Sets the position gain kp, in (0, max_kp], of the servos `actuators`.

  MJCF's `kp` attribute sets both the gain and the matching bias term
  (gainprm[0] = kp, biasprm[1] = -kp), so the servo stays a true position servo.
  """
  actuators: typing.ClassVar[tuple] = ()
  max_kp: typing.ClassVar[float] = 0.0
  kp: float

  def __post_init__(self):
    self._check('kp', validation.positive, self.max_kp)

  def apply(self, root):
    for actuator in self.actuators:
      root.find('actuator', actuator).kp = self.kp


@_register
@dataclasses.dataclass(frozen=True)
class SetArmKp(_SetKp):
  """Sets the position gain kp (N m/rad) of all six arm servos."""
  name: typing.ClassVar[str] = 'set_arm_kp'
  actuators: typing.ClassVar[tuple] = model.ARM_ACTUATORS
  max_kp: typing.ClassVar[float] = MAX_ARM_KP


@_register
@dataclasses.dataclass(frozen=True)
class SetFingerKp(_SetKp):
  """Sets the position gain kp (N/m) of both finger servos: the squeeze force per m of
  commanded closing past the object."""
  name: typing.ClassVar[str] = 'set_finger_kp'
  actuators: typing.ClassVar[tuple] = model.FINGER_ACTUATORS
  max_kp: typing.ClassVar[float] = MAX_FINGER_KP


@_register
@dataclasses.dataclass(frozen=True)
class SetJointDamping(Composer):
  """Sets the damping of the named joints (default: the six arm joints).

  N m s/rad for the arm's hinges, N s/m for the fingers' slides.
  """
  name: typing.ClassVar[str] = 'set_joint_damping'
  damping: float
  joints: tuple = model.ARM_JOINTS

  def __post_init__(self):
    self._check('damping', validation.number_in_range, 0.0, MAX_DAMPING, True)
    self._check('joints', _names, model.ARM_JOINTS + model.FINGER_JOINTS)

  def apply(self, root):
    for joint in self.joints:
      root.find('joint', joint).damping = self.damping


@_register
@dataclasses.dataclass(frozen=True)
class SetArmForceLimits(Composer):
  """Limits the torque (N m) of the named arm servos (default: all six) to [-limit, limit]."""
  name: typing.ClassVar[str] = 'set_arm_force_limits'
  limit: float
  actuators: tuple = model.ARM_ACTUATORS

  def __post_init__(self):
    self._check('limit', validation.positive, MAX_FORCE_LIMIT)
    self._check('actuators', _names, model.ARM_ACTUATORS)

  def apply(self, root):
    for name in self.actuators:
      actuator = root.find('actuator', name)
      actuator.forcelimited = True
      actuator.forcerange = [-self.limit, self.limit]


@_register
@dataclasses.dataclass(frozen=True)
class SetGraspContacts(Composer):
  """Sets sliding and torsional friction and condim of the finger pads and the object.

  Args:
    friction: sliding friction coefficient, in (0, 5].
    torsional_friction: torsional coefficient (m), in [0, 0.1]; it resists the
      object turning about the pads' normal, which condim 4 or 6 enables.
    condim: 3, 4 or 6.
  """
  name: typing.ClassVar[str] = 'set_grasp_contacts'
  friction: float
  torsional_friction: float
  condim: int

  def __post_init__(self):
    self._check('friction', validation.positive, MAX_FRICTION)
    self._check('torsional_friction', validation.number_in_range, 0.0, MAX_TORSIONAL_FRICTION, True)
    self._set('condim', _condim(self._argument('condim'), self.condim))

  def apply(self, root):
    for geom in model.FINGER_GEOMS + (model.OBJECT_GEOM,):
      element = root.find('geom', geom)
      rolling = model.inherited_value(element, 'friction')[2]
      element.friction = [self.friction, self.torsional_friction, rolling]
      element.condim = self.condim


@_register
@dataclasses.dataclass(frozen=True)
class SetContactSolver(Composer):
  """Sets the friction cone ('pyramidal' or 'elliptic') and impratio, in [1, 100].

  An elliptic cone with a high impratio (the ratio of frictional to normal
  constraint impedance) makes friction stiff enough that a squeezed object does
  not creep out of the grasp.
  """
  name: typing.ClassVar[str] = 'set_contact_solver'
  cone: str
  impratio: float

  def __post_init__(self):
    validation.choice(self._argument('cone'), self.cone, CONES)
    self._check('impratio', validation.number_in_range, 1.0, MAX_IMPRATIO, True)

  def apply(self, root):
    root.option.cone = self.cone
    root.option.impratio = self.impratio


@_register
@dataclasses.dataclass(frozen=True)
class PlaceObject(Composer):
  """Moves the object's resting position to floor coordinates `xy` (m)."""
  name: typing.ClassVar[str] = 'place_object'
  changes: typing.ClassVar[tuple] = ('object_xy',)
  xy: tuple

  def __post_init__(self):
    self._check('xy', _floor_xy)

  def apply(self, root):
    body = root.find('body', model.OBJECT_BODY)
    body.pos = [self.xy[0], self.xy[1], body.pos[2]]


@_register
@dataclasses.dataclass(frozen=True)
class PlaceGoal(Composer):
  """Moves the goal site to `xyz` (m), on or above the floor."""
  name: typing.ClassVar[str] = 'place_goal'
  changes: typing.ClassVar[tuple] = ('goal',)
  xyz: tuple

  def __post_init__(self):
    self._check('xyz', _over_floor)

  def apply(self, root):
    root.find('site', model.GOAL_SITE).pos = list(self.xyz)


@_register
@dataclasses.dataclass(frozen=True)
class AddObject(Composer):
  """Adds a free cube, `body`, resting on the floor at `xy` (m), with a grasp weld of its own.

  Its free joint is `<body>_joint`, its geom `<body>_geom`, its centre site
  `<body>_center` and its weld to the gripper `<body>_grasp` (off, made like the
  scene's `grasp`); the free joint follows every joint of the scene in qpos. The
  physics answers for it by name (`physics.object_position(body)`, `held(body)`).
  `friction` is its (sliding, torsional, rolling) triple and `condim` its contacts';
  they and `density` default to the scene object's.
  """
  name: typing.ClassVar[str] = 'add_object'
  body: str
  half_size: float
  xy: tuple
  density: float = model.OBJECT_DENSITY
  rgba: tuple = ADDED_OBJECT_RGBA
  friction: tuple = model.OBJECT_FRICTION
  condim: int = model.OBJECT_CONDIM

  def __post_init__(self):
    _check_new_name(self._argument('body'), self.body, ADDED_OBJECT_SUFFIXES)
    self._check('half_size', _object_half)
    self._check('xy', _floor_xy)
    self._check('density', validation.positive, MAX_DENSITY)
    self._check('rgba', _vector, 4, 0.0, 1.0)
    self._check('friction', _vector, 3, 0.0,
                [MAX_FRICTION, MAX_TORSIONAL_FRICTION, MAX_ROLLING_FRICTION])
    self._set('condim', _condim(self._argument('condim'), self.condim))

  def apply(self, root):
    joint, geom, site, weld = (self.body + suffix for suffix in ADDED_OBJECT_SUFFIXES)
    body = root.worldbody.add('body', name=self.body,
                              pos=[self.xy[0], self.xy[1], self.half_size])
    body.add('freejoint', name=joint)
    body.add('geom', name=geom, type='box', size=[self.half_size] * 3,
             density=self.density, condim=self.condim, friction=list(self.friction),
             rgba=list(self.rgba))
    centre = root.find('site', model.OBJECT_SITE)
    body.add('site', name=site, size=centre.size, group=centre.group)
    grasp = root.find('equality', model.WELD)
    root.equality.add('weld', name=weld, body1=self.body, body2=grasp.body2, active=False,
                      solref=grasp.solref)
    _list(root, OBJECTS_TEXT, self.body)


@_register
@dataclasses.dataclass(frozen=True)
class AddGoal(Composer):
  """Adds a visible goal site `site` at `xyz` (m), shaped as the scene's goal.

  The physics answers for it by name (`physics.goal_position(site)`); a task's
  plan names it (`plans.place(object, site)`).
  """
  name: typing.ClassVar[str] = 'add_goal'
  site: str
  xyz: tuple
  rgba: tuple = ADDED_GOAL_RGBA

  def __post_init__(self):
    _check_new_name(self._argument('site'), self.site)
    self._check('xyz', _over_floor)
    self._check('rgba', _vector, 4, 0.0, 1.0)

  def apply(self, root):
    goal = root.find('site', model.GOAL_SITE)
    root.worldbody.add('site', name=self.site, pos=list(self.xyz), type=goal.type,
                       size=goal.size, rgba=list(self.rgba))
    _list(root, GOALS_TEXT, self.site)


@_register
@dataclasses.dataclass(frozen=True)
class AddObstacle(Composer):
  """Adds a static box geom `geom` of half-extents `half_size` (m) centred at `pos` (m).

  Its name joins the model's custom text OBSTACLES_TEXT, the list by which the
  physics knows its obstacles and the tasks judge them: refused at load where it
  overlaps the arm, the object, a goal or a planned path, and a contact with the
  robot or the object fails the episode (failure_reason `collision`).
  """
  name: typing.ClassVar[str] = 'add_obstacle'
  geom: str
  half_size: tuple
  pos: tuple

  def __post_init__(self):
    _check_new_name(self._argument('geom'), self.geom)
    self._check('half_size', _vector, 3, MIN_OBSTACLE_HALF, MAX_OBSTACLE_HALF)
    self._check('pos', _over_floor)

  def apply(self, root):
    root.worldbody.add('geom', name=self.geom, type='box', size=list(self.half_size),
                       pos=list(self.pos), rgba=list(OBSTACLE_RGBA))
    _list(root, OBSTACLES_TEXT, self.geom)


def _list(root, text_name, name):
  """Appends `name` to the model's custom text `text_name`, making it if need be."""
  listed = root.find('text', text_name)
  if listed is None:
    root.custom.add('text', name=text_name, data=name)
  else:
    listed.data = f'{listed.data} {name}'


def _vector(argument, value, size, low, high):
  """Returns `value` as a tuple of `size` floats within [low, high] (see `validation.vector`)."""
  return tuple(float(entry) for entry in validation.vector(argument, value, size, low, high))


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
