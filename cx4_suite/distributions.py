"""Distributions: composer values drawn afresh every episode, from the task's own random.

A distribution is a value like a composer: a frozen dataclass with a readable
repr, compared by value, round-tripping through plain JSON:

    mass = Uniform(0.02, 0.5)
    scene = [composers.set_object_mass(mass)]      # a new mass every reset()
    assert from_dict(mass.to_dict()) == mass
    # {'distribution': 'Uniform', 'low': 0.02, 'high': 0.5}

`draw(random)` takes one value with a `numpy.random.RandomState`; `extremes`
are the values the load-time checks hold the scene to (the bounds of a range,
every value of a choice), and `nominal` the one the model is compiled with
before the first episode draws its own.
"""

import dataclasses
import math
import typing

from cx4_suite import errors
from cx4_suite import validation

_DISTRIBUTIONS = {}  # name -> class, filled by @_register


def _register(cls):
  _DISTRIBUTIONS[cls.__name__] = cls
  return cls


@dataclasses.dataclass(frozen=True)
class Distribution:
  """A value drawn every episode: `draw(random)`."""

  def draw(self, random):
    """Returns one value drawn with `random` (a `numpy.random.RandomState`)."""
    raise NotImplementedError

  @property
  def extremes(self):
    """The values the load-time checks hold the scene to, in order."""
    raise NotImplementedError

  @property
  def nominal(self):
    """The value the model is compiled with before the first episode draws its own."""
    raise NotImplementedError

  def checked(self, check):
    """Returns this distribution with each extreme replaced by `check(extreme)` (a value
    check that returns the value as it stores it, or raises)."""
    raise NotImplementedError

  def to_dict(self):
    """Returns a JSON-ready dict naming the distribution and its arguments."""
    return {'distribution': type(self).__name__,
            **{field.name: (list(value) if isinstance(value, tuple) else value)
               for field in dataclasses.fields(self)
               for value in (getattr(self, field.name),)}}


@_register
@dataclasses.dataclass(frozen=True)
class Uniform(Distribution):
  """Uniform between `low` and `high`, low < high."""
  low: float
  high: float

  def __post_init__(self):
    low = _number('Uniform low', self.low)
    high = _number('Uniform high', self.high)
    if not low < high:
      raise validation.invalid('Uniform high', f'must be above low = {low:g}', self.high)
    object.__setattr__(self, 'low', low)
    object.__setattr__(self, 'high', high)

  def draw(self, random):
    return random.uniform(self.low, self.high)

  @property
  def extremes(self):
    return (self.low, self.high)

  @property
  def nominal(self):
    return (self.low + self.high) / 2

  def checked(self, check):
    return type(self)(check(self.low), check(self.high))


@_register
@dataclasses.dataclass(frozen=True)
class LogUniform(Uniform):
  """Uniform in the logarithm between `low` and `high`, 0 < low < high: each factor of ten
  as likely as the next."""

  def __post_init__(self):
    super().__post_init__()
    if self.low <= 0.0:
      raise validation.invalid('LogUniform low', 'must be above 0', self.low)

  def draw(self, random):
    return math.exp(random.uniform(math.log(self.low), math.log(self.high)))

  @property
  def nominal(self):
    return math.sqrt(self.low * self.high)


@_register
@dataclasses.dataclass(frozen=True)
class Choice(Distribution):
  """One of `values`, each as likely."""
  values: tuple

  def __post_init__(self):
    if isinstance(self.values, (str, bytes, dict)) or not isinstance(
        self.values, typing.Sequence) or not self.values:
      raise validation.invalid('Choice values', 'must be a non-empty list of numbers',
                               self.values)
    object.__setattr__(self, 'values', tuple(
        _number(f'Choice values[{index}]', value) for index, value in enumerate(self.values)))

  def draw(self, random):
    return self.values[random.randint(len(self.values))]

  @property
  def extremes(self):
    return self.values

  @property
  def nominal(self):
    return self.values[0]

  def checked(self, check):
    return type(self)(tuple(check(value) for value in self.values))


def _number(name, value):
  """Returns `value` as a float if it is a finite real number."""
  number = validation.finite_number(value)
  if number is None:
    raise validation.invalid(name, 'must be a finite number', value)
  return number


def available():
  """Returns the names of every distribution, sorted."""
  return sorted(_DISTRIBUTIONS)


def factory(name):
  """Returns the distribution class named `name` ('Uniform', 'LogUniform', 'Choice').

  Raises:
    UnknownNameError: for any other name.
  """
  if name not in _DISTRIBUTIONS:
    raise errors.UnknownNameError(
        f'distribution {name!r} does not exist; available: {", ".join(available())}')
  return _DISTRIBUTIONS[name]


def is_dict(data):
  """Whether `data` is a dict that describes a distribution (`Distribution.to_dict()`)."""
  return isinstance(data, dict) and 'distribution' in data


def from_dict(data):
  """Returns the distribution `data` (a `Distribution.to_dict()` result) describes.

  Raises:
    UnknownNameError: for a name that is not a distribution's.
    InvalidParameterError: for a malformed dict or bad arguments.
  """
  if not is_dict(data) or not isinstance(data['distribution'], str):
    raise errors.InvalidParameterError(
        f"a distribution dict must be {{'distribution': NAME, ...arguments}}, got {data!r}")
  cls = factory(data['distribution'])
  arguments = {key: value for key, value in data.items() if key != 'distribution'}
  try:
    return cls(**arguments)
  except TypeError as mismatch:
    raise errors.InvalidParameterError(
        f'distribution {data["distribution"]!r}: {mismatch}') from None


def drawn(value):
  """Whether `value` is a distribution."""
  return isinstance(value, Distribution)
