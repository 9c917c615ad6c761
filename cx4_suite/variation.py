"""What of a scene varies from one episode to the next, and how a draw reaches the model.

A composer whose value is a distribution (`cx4_suite.distributions`) is compiled
with its nominal value; each episode the task draws every such value from its own
random, in the scene's order, and writes the drawn composers into the compiled
model where MuJoCo keeps them (`Composer.update`, through a `ModelEditor`), which
then derives what the compiler derives from them (`ModelEditor.settle`):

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

This follows MuJoCo's documentation of changes to an mjModel between steps
(https://mujoco.readthedocs.io, Programming > Simulation > mjModel changes): a
field the simulation reads as it is may be written directly, and a constant the
compiler derives from others is not updated by MuJoCo until recomputed, here with
`mj_setConst` ("set constant fields of mjModel, corresponding to qpos0
configuration") where it computes them, and by the compiler's own arithmetic for
the rest (a box's mass and inertia, its bounds, the starts, stat.meanmass,
meaninertia and meansize). Nothing is recompiled: `tests/test_variation.py` holds
the edited model to a fresh compile of the drawn values, array by array, and
their episodes hash for hash.
"""

import itertools
import math

import mujoco
import numpy as np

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
    derives the rest; the caller resets the data to the new start."""
    editor = ModelEditor(physics, self.densities)
    for composer in fixed:
      composer.update(editor)
    editor.settle()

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



class ModelEditor:
  """Edits of a compiled model, each writing what the compiler derives from the MJCF
  attribute it stands for (the composers' `update`); `settle` then derives the rest."""

  def __init__(self, physics, densities):
    """Args:
      physics: the cx4 `Physics` whose model is edited.
      densities: {object: its density (kg/m^3), or None where its mass is set}.
    """
    self.physics = physics
    self._raw = physics.model.ptr
    self._densities = densities

  def set_object_mass(self, name, mass):
    """Sets object `name`'s mass (kg), and its cube's inertia for that mass."""
    raw, ids = self._raw, self.physics.object_ids(name)
    raw.body_mass[ids.body] = mass
    raw.body_inertia[ids.body] = _box_inertia(mass, raw.geom_size[ids.geom])

  def resize_object(self, name, half):
    """Resizes object `name`'s cube to half-size `half` (m): its geom's size and bounds, and
    its mass (the new volume's at its density, or the mass set) and inertia."""
    raw, ids = self._raw, self.physics.object_ids(name)
    raw.geom_size[ids.geom] = half
    raw.geom_rbound[ids.geom] = math.sqrt(half * half + half * half + half * half)
    raw.geom_aabb[ids.geom][3:] = half
    density = self._densities[model.object_parts(name).body]
    mass = raw.body_mass[ids.body] if density is None else density * (half * half * half * 8)
    self.set_object_mass(name, mass)

  def set_object_start(self, name, xy):
    """Moves where object `name` starts to floor coordinates `xy` (m)."""
    self._raw.body_pos[self.physics.object_ids(name).body][:2] = xy

  def set_goal_position(self, xyz, name=None):
    """Moves goal site `name` (None: the scene's own) to `xyz` (m)."""
    self.physics.set_goal_position(xyz, name)

  def set_object_friction(self, name, friction):
    """Sets object `name`'s (sliding, torsional, rolling) friction."""
    self._raw.geom_friction[self.physics.object_ids(name).geom] = friction

  def set_grasp_friction(self, sliding, torsional):
    """Sets the sliding and torsional friction of the finger pads and the scene's cube."""
    for geom in self.physics.finger_geom_ids + [self.physics.object_ids().geom]:
      self._raw.geom_friction[geom][:2] = (sliding, torsional)

  def set_servo_kp(self, actuators, kp):
    """Sets the position gain of the servos named `actuators`, and the bias that keeps each a
    position servo (gainprm[0] = kp, biasprm[1] = -kp, as MJCF's kp)."""
    for name in actuators:
      actuator = self.physics.model.name2id(name, 'actuator')
      self._raw.actuator_gainprm[actuator][0] = kp
      self._raw.actuator_biasprm[actuator][1] = -kp

  def set_joint_damping(self, joints, damping):
    """Sets the damping of the (one-dof) joints named `joints`."""
    for name in joints:
      self._raw.dof_damping[self._raw.jnt_dofadr[self.physics.model.name2id(name, 'joint')]] = (
          damping)

  def set_force_limits(self, actuators, limit):
    """Limits the force of the actuators named `actuators` to [-limit, limit]."""
    for name in actuators:
      actuator = self.physics.model.name2id(name, 'actuator')
      self._raw.actuator_forcelimited[actuator] = 1
      self._raw.actuator_forcerange[actuator] = (-limit, limit)

  def settle(self):
    """Derives from the edited model what the compiler derives: every object's start
    (`model.seat`) as its body's position and its free joint's qpos0, qpos_spring and
    keyframe values; then `mj_setConst`'s constants at qpos0 (subtree masses, inverse
    weights, dof_M0, dof lengths, the welds' relative poses, ...) and the compiler's
    stat.meanmass, stat.meaninertia and stat.meansize."""
    physics, raw = self.physics, self._raw
    names = physics.object_names()
    ids = {name: physics.object_ids(name) for name in names}
    centres = model.seat({name: raw.body_pos[ids[name].body][:2].tolist() for name in names},
                         {name: float(raw.geom_size[ids[name].geom][0]) for name in names},
                         physics.object_starts())
    for name, centre in centres.items():
      adr = ids[name].qpos
      raw.body_pos[ids[name].body] = centre
      pose = np.concatenate([centre, raw.body_quat[ids[name].body]])
      raw.qpos0[adr:adr + 7] = pose
      raw.qpos_spring[adr:adr + 7] = pose
      raw.key_qpos[:, adr:adr + 7] = pose
    scratch = mujoco.MjData(raw)
    mujoco.mj_setConst(raw, scratch)
    raw.stat.meanmass = _mean(raw.body_mass[1:].tolist())
    raw.stat.meaninertia = _mean(raw.dof_M0.tolist())
    raw.stat.meansize = _mean_size(raw, scratch)


def _box_inertia(mass, half):
  """The principal inertia (kg m^2) of a box of `mass` (kg) and half-sizes `half` (m), as the
  compiler computes it."""
  x, y, z = half.tolist()
  return (mass * (y * y + z * z) / 3, mass * (x * x + z * z) / 3, mass * (x * x + y * y) / 3)


def _mean(values):
  """The mean of `values` summed in order, as the compiler sums its statistics."""
  total = 0.0
  for value in values:
    total += value
  return total / len(values)


def _mean_size(raw, data):
  """Returns stat.meansize as the compiler computes it from `data` at qpos0: the mean over
  the bodies of the farthest of the joint anchors of the body and its children from its
  centre of mass, and of its geoms' bounding spheres, at least 1e-5 m each."""
  xipos, xanchor, geom_xpos = data.xipos.tolist(), data.xanchor.tolist(), data.geom_xpos.tolist()
  size = [0.0] * raw.nbody
  for joint, body in enumerate(raw.jnt_bodyid.tolist()):
    for owner in (body, int(raw.body_parentid[body])):
      size[owner] = max(size[owner], _distance(xipos[owner], xanchor[joint]))
  size[0] = 0.0
  rbound = raw.geom_rbound.tolist()
  for body in range(1, raw.nbody):
    first = int(raw.body_geomadr[body])
    for geom in range(first, first + int(raw.body_geomnum[body])):
      if rbound[geom] > 0:
        size[body] = max(size[body], rbound[geom] + _distance(xipos[body], geom_xpos[geom]))
  total = 0.0
  for body in range(1, raw.nbody):
    total += max(size[body], 1e-5) / (raw.nbody - 1)
  return total


def _distance(a, b):
  """The distance of two points (m) in the compiler's arithmetic (mju_dist3)."""
  dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
  return math.sqrt(dx * dx + dy * dy + dz * dz)
