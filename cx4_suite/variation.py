"""What of a scene varies from one episode to the next, and how a draw reaches the model.

A composer whose value is a distribution (`cx4_suite.distributions`) is compiled
with its nominal value; each episode the task draws every such value from its own
random, in the scene's order, and writes the drawn composers into the compiled
model where MuJoCo keeps them (`Composer.update`), then has the physics derive
what the compiler derives from them (`Physics.settle_model`):

| value | written in place | derived |
|---|---|---|
| object mass | body_mass, body_inertia (the cube's) | mj_setConst: subtree masses, inverse weights, dof_M0; stat.meanmass, meaninertia |
| object half-size | geom_size, geom_rbound, geom_aabb; mass (by density) and inertia | the start (body_pos, qpos0, qpos_spring, keyframes) of it and the cubes on it; mj_setConst, as above, with dof lengths and the welds' poses at qpos0 |
| object start xy | body_pos | as for the half-size |
| friction (object, pads) | geom_friction | nothing: contacts read it each step |
| servo kp | actuator_gainprm[0], actuator_biasprm[1] | nothing |
| joint damping | dof_damping | nothing |
| force limit | actuator_forcelimited, actuator_forcerange | nothing |
| goal position | site_pos | nothing |

This follows MuJoCo's documentation on changing mjModel fields at runtime: fields
the simulation reads as they are may be written directly; constants the compiler
derives at qpos0 are recomputed with `mj_setConst`; stat.meanmass and
stat.meaninertia, which the compiler computes beside it, are recomputed here, and
stat.meansize (the renderer's length unit) keeps its compiled value. Nothing is
recompiled: `tests/test_variation.py` holds the edited model to a fresh compile
of the drawn values, array by array, and their episodes hash for hash.
"""

import itertools

from cx4_suite import composers as composers_lib
from cx4_suite import errors
from cx4_suite import model

# The facts whose values the load-time checks depend on: a scene varying them is checked at
# every combination of their extremes (at most MAX_CORNERS).
GEOMETRIC_FACTS = ('object_xy', 'object_half', 'goal')
MAX_CORNERS = 64
MJCF_DENSITY = 1000.0  # kg/m^3, a geom's density where MJCF sets none


class Variation:
  """The composers of a scene that vary per episode, in the scene's order."""

  def __init__(self, composers=(), root=None):
    """Args:
      composers: the scene's composers, in order (none: a scene that does not vary).
      root: the MJCF root they composed, whose objects' densities a resize keeps.

    Raises:
      InvalidParameterError: for two composers that vary the same value.
    """
    self.composers = tuple(composer for composer in composers if composer.varying)
    self.densities = {}
    for name in composers_lib.object_names(root) if self.composers else ():
      geom = root.find('geom', model.object_parts(name).geom)
      density = MJCF_DENSITY if geom.density is None else float(geom.density)
      self.densities[name] = None if geom.mass is not None else density
    seen = {}
    for composer in self.composers:
      for label in self._labels(composer):
        if label in seen:
          raise errors.InvalidParameterError(
              f'{seen[label]!r} and {composer!r} both vary {label}: vary each value once')
        seen[label] = composer

  def __bool__(self):
    return bool(self.composers)

  def draw(self, random):
    """Returns (the scene's varying composers with values drawn with `random`, in order,
    {label: value drawn}); a label names the composer, its object if not the scene's own,
    and the field (`set_object_mass.mass`, `resize_object[red].half_size`)."""
    fixed, drawn = [], {}
    for composer in self.composers:
      one, values = composer.draw(random)
      fixed.append(one)
      drawn.update({_label(composer, field): value for field, value in values.items()})
    return fixed, drawn

  def apply(self, physics, fixed):
    """Writes the fixed composers `fixed` (a draw's, a corner's) into `physics`' model and
    has it derive the rest; the caller resets the data to the new start."""
    for composer in fixed:
      composer.update(physics, self.densities)
    physics.settle_model()

  def nominal(self):
    """Returns the varying composers at their nominal values, as the model was compiled."""
    return [composer.nominal() for composer in self.composers]

  def corners(self):
    """Returns the (fixed composers, {label: value}) the load-time checks hold the scene to:
    every combination of the extremes of the composers that vary GEOMETRIC_FACTS (the others
    at their nominal values), with the values taken; none when no such composer varies.

    Raises:
      InvalidParameterError: for more than MAX_CORNERS combinations.
    """
    geometric = [index for index, composer in enumerate(self.composers)
                 if set(composer.changes) & set(GEOMETRIC_FACTS)]
    if not geometric:
      return []
    choices = [self.composers[index].corners() if index in geometric
               else [(self.composers[index].nominal(), {})]
               for index in range(len(self.composers))]
    count = 1
    for options in choices:
      count *= len(options)
    if count > MAX_CORNERS:
      raise errors.InvalidParameterError(
          f'the scene varies {count} combinations of extremes of starts, sizes and goals'
          f' ({", ".join(repr(self.composers[i]) for i in geometric)}); the load-time checks'
          f' hold a scene to each, up to {MAX_CORNERS}: vary fewer of them')
    corners = []
    for corner in itertools.product(*choices):
      values = {_label(original, field): value for original, (_, taken) in
                zip(self.composers, corner) for field, value in taken.items()}
      corners.append(([fixed for fixed, _ in corner], values))
    return corners

  def _labels(self, composer):
    return [_label(composer, label) for label, _ in composer.distributions_in()]


def _label(composer, field):
  """The metric name of `composer`'s drawn `field`."""
  subject = composer.subject
  where = '' if subject in (None, model.OBJECT_BODY, model.GOAL_SITE) else f'[{subject}]'
  return f'{composer.name}{where}.{field}'

