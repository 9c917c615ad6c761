"""Validated MJCF edits ("composers") that turn the base scene into a task's model.

A composer is a function from an `mjcf.RootElement` to the changed root. Each
factory here checks its arguments when it is called, so a bad value fails
before any model is built:

    root = compose(model.load_scene(), [shrink_object(0.0075), set_arm_kp(3200)])
"""

from cx4_suite import model
from cx4_suite import validation

MAX_OBJECT_HALF = 0.05  # m: a 10 cm cube, the widest gap of the fully open gripper
MAX_ARM_KP = 50000.0  # N m/rad: beyond this the explicit servo spring destabilises the 2 ms step
MAX_FINGER_KP = 5000.0  # N/m
MAX_FRICTION = 5.0
CONDIMS = (3, 4, 6)  # sliding; + torsional; + rolling friction
CONES = ('pyramidal', 'elliptic')
MAX_IMPRATIO = 100.0
WORKSPACE_HEIGHT_MAX = 1.0  # m, highest goal a composer accepts


def compose(root, composers):
  """Applies `composers` to `root` in order and returns the changed root."""
  for composer in composers:
    root = composer(root)
  return root


def resize_object(half_size):
  """Sets the object cube's half-size (m), keeping it resting on the floor."""
  half_size = validation.positive('object half-size', half_size, MAX_OBJECT_HALF)

  def composer(root):
    root.find('geom', model.OBJECT_GEOM).size = [half_size] * 3
    body = root.find('body', model.OBJECT_BODY)
    body.pos = [body.pos[0], body.pos[1], half_size]
    return root
  return composer


def shrink_object(half_size):
  """Makes the object cube smaller: half-size (m) up to the default 0.02."""
  validation.positive('object half-size', half_size, model.DEFAULT_OBJECT_HALF)
  return resize_object(half_size)


def limit_finger_travel(max_opening):
  """Limits each finger's travel (joint range and actuator ctrlrange) to [0, max_opening] m."""
  max_opening = validation.positive('finger travel', max_opening, model.FINGER_TRAVEL_MAX)

  def composer(root):
    for joint in model.FINGER_JOINTS:
      root.find('joint', joint).range = [0.0, max_opening]
    for actuator in model.FINGER_ACTUATORS:
      root.find('actuator', actuator).ctrlrange = [0.0, max_opening]
    return root
  return composer


def set_arm_kp(kp):
  """Sets the position gain kp (N m/rad) of all six arm servos.

  MJCF's `kp` attribute sets both the gain and the matching bias term
  (gainprm[0] = kp, biasprm[1] = -kp), so the servo stays a true position servo.
  """
  return _set_kp(model.ARM_ACTUATORS, validation.positive('kp', kp, MAX_ARM_KP))


def set_finger_kp(kp):
  """Sets the position gain kp (N/m) of both finger servos: the squeeze force per m of
  commanded closing past the object."""
  return _set_kp(model.FINGER_ACTUATORS, validation.positive('finger kp', kp, MAX_FINGER_KP))


def _set_kp(actuators, kp):
  """Returns a composer that sets the position actuators' kp."""
  def composer(root):
    for actuator in actuators:
      root.find('actuator', actuator).kp = kp
    return root
  return composer


def set_grasp_contacts(friction, torsional_friction, condim):
  """Sets sliding and torsional friction and condim of the finger pads and the object.

  Args:
    friction: sliding friction coefficient, in (0, 5].
    torsional_friction: torsional coefficient (m), in [0, 0.1]; it resists the
      object turning about the pads' normal, which condim 4 or 6 enables.
    condim: 3, 4 or 6.
  """
  friction = validation.positive('friction', friction, MAX_FRICTION)
  torsional_friction = validation.number_in_range('torsional friction', torsional_friction,
                                                  0.0, 0.1, low_inclusive=True)
  condim = validation.choice('condim', condim, CONDIMS)

  def composer(root):
    for geom in model.FINGER_GEOMS + (model.OBJECT_GEOM,):
      element = root.find('geom', geom)
      rolling = element.friction[2] if element.friction is not None else 0.0001
      element.friction = [friction, torsional_friction, rolling]
      element.condim = condim
    return root
  return composer


def set_contact_solver(cone, impratio):
  """Sets the friction cone ('pyramidal' or 'elliptic') and impratio, in [1, 100].

  An elliptic cone with a high impratio (the ratio of frictional to normal
  constraint impedance) makes friction stiff enough that a squeezed object does
  not creep out of the grasp.
  """
  cone = validation.choice('cone', cone, CONES)
  impratio = validation.number_in_range('impratio', impratio, 1.0, MAX_IMPRATIO, True)

  def composer(root):
    root.option.cone = cone
    root.option.impratio = impratio
    return root
  return composer


def place_object(xy):
  """Moves the object's resting position to floor coordinates `xy` (m)."""
  xy = validation.vector('object position', xy, 2,
                         -model.FLOOR_HALF_EXTENT, model.FLOOR_HALF_EXTENT)

  def composer(root):
    body = root.find('body', model.OBJECT_BODY)
    body.pos = [xy[0], xy[1], body.pos[2]]
    return root
  return composer


def place_goal(xyz):
  """Moves the goal site to `xyz` (m), on or above the floor."""
  extent = model.FLOOR_HALF_EXTENT
  xyz = validation.vector('goal position', xyz, 3,
                          [-extent, -extent, 0.0], [extent, extent, WORKSPACE_HEIGHT_MAX])

  def composer(root):
    root.find('site', model.GOAL_SITE).pos = list(xyz)
    return root
  return composer


def chapter_pick_place():
  """The chapter's 21.5 setup: a 1.5 cm cube at (0.18, 0.30), 12 mm finger travel, kp 3200."""
  return [shrink_object(0.0075), place_object((0.18, 0.30)),
          limit_finger_travel(0.012), set_arm_kp(3200)]

