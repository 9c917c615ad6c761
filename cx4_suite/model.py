"""The CX4 A601C model files, the names code relies on, and the facts read from them.

Numbers that the XML states (the home pose, the finger travel, the pad sizes
and friction, the servos' gains, the object's friction and density, where the
pedestal and the goal stand) are read from it, not copied here; what is here is names, and the
workspace that the model's kinematics give a top-down tool.
"""

import functools
import importlib.resources
import math
import pathlib
from typing import NamedTuple

import numpy as np
from dm_control import mjcf

SCENE_XML = 'cx4_a601c_simulation.xml'

ARM_JOINTS = tuple(f'joint_j{i}' for i in range(1, 7))
ARM_ACTUATORS = tuple(f'pos_j{i}' for i in range(1, 7))
FINGER_JOINTS = ('joint_left_finger', 'joint_right_finger')
FINGER_ACTUATORS = ('pos_gripper_left', 'pos_gripper_right')
FINGER_BODIES = ('left_finger', 'right_finger')
FINGER_GEOMS = ('left_finger_geom', 'right_finger_geom')
PALM_GEOM = 'palm_geom'

END_EFFECTOR_SITE = 'end_effector'
FLOOR_GEOM = 'floor'
GRIPPER_BODY = 'gripper_mount'
ROBOT_ROOT_BODY = 'base_link'  # the arm's root: its subtree's geoms are the robot's
OBJECT_BODY = 'target_object'
OBJECT_JOINT = 'object_joint'
OBJECT_GEOM = 'object_geom'
OBJECT_SITE = 'object_center'
GOAL_SITE = 'goal_position'
WELD = 'grasp'  # the equality constraint that welds the object to the gripper
# An added object's free joint, geom, centre site and grasp weld: its body's name and these.
ADDED_OBJECT_SUFFIXES = ('_joint', '_geom', '_center', '_grasp')
HOME_KEY = 'home'  # the keyframe of the chapter's start pose

TOP_DOWN_AXIS = (0.0, 0.0, -1.0)  # the world direction of a top-down tool

# Where a top-down tool reaches from the floor up to 0.16 m, starting the IK from
# the home pose: a ring sector around the base axis, in front of the arm (-X). Nearer
# the base the forearm stands vertical over the tool and the wrist is singular
# (joint_j5 = 0); farther out the floor is out of reach. The base axis is BASE_XY.
WORKSPACE_RADIUS = (0.30, 0.37)  # m from the base axis
WORKSPACE_ANGLE = 1.0  # rad either side of -X
WORKSPACE_HEIGHT = (0.02, 0.16)  # m, tool point above the floor


def data_dir(name):
  """Returns the directory of the package's data folder `name` ('xml', 'viewer_configs').

  An installed wheel carries the folder inside the package (cx4_suite/xml); an
  editable install of a source checkout keeps it at the repository's top level.
  The folders hold no `__init__.py` on purpose: a top-level package named `xml`
  would shadow the standard library's whenever the repository root is on sys.path.
  """
  installed = pathlib.Path(str(importlib.resources.files('cx4_suite'))) / name
  if installed.is_dir():
    return installed
  return pathlib.Path(__file__).resolve().parent.parent / name


class ObjectParts(NamedTuple):
  """The names of one free object's parts in the model."""
  body: str
  joint: str  # its free joint
  geom: str  # its box
  site: str  # at its centre
  weld: str  # its grasp weld to the gripper


def object_parts(name=OBJECT_BODY):
  """Returns the `ObjectParts` of object `name` (None: the scene's own cube), the one table
  by which composers and the physics name every object's parts.

  The scene's cube keeps the chapter's names (object_joint, object_geom, object_center,
  grasp), which the chapter's code indexes; an added object's are its body's name with
  ADDED_OBJECT_SUFFIXES.
  """
  if name is None or name == OBJECT_BODY:
    return ObjectParts(OBJECT_BODY, OBJECT_JOINT, OBJECT_GEOM, OBJECT_SITE, WELD)
  return ObjectParts(name, *(name + suffix for suffix in ADDED_OBJECT_SUFFIXES))


def parse_starts(text):
  """Returns {object: the object it starts on} of a starts text (`format_starts`); an object
  not listed starts on the floor."""
  return dict(entry.split(':') for entry in text.split())


def format_starts(starts):
  """Returns the text of `starts` ({object: the object below}), the form a model's custom
  text keeps it in."""
  return ' '.join(f'{name}:{below}' for name, below in starts.items())


def seat(positions, halves, starts):
  """Returns {object: centre (x, y, z), m} of cubes of half-sizes `halves` that start as
  `starts` says (`parse_starts`): on the floor at their own `positions` (x, y), or centred on
  the top of the cube below.

  The one arithmetic of a start's height, which the composers use on the MJCF and the
  physics on the compiled model, so both give a start the same floats.
  """
  centres = {}

  def centre(name, chain):
    if name not in centres:
      below = starts.get(name)
      if below is None:
        centres[name] = (positions[name][0], positions[name][1], 0.0 + halves[name])
      elif below in chain:
        raise ValueError(f'the objects {" on ".join(chain + (below,))} rest on each other')
      else:
        lower = centre(below, chain + (below,))
        centres[name] = (lower[0], lower[1], lower[2] + halves[below] + halves[name])
    return centres[name]

  for name in positions:
    centre(name, (name,))
  return centres


def xml_path(filename=SCENE_XML):
  """Returns the path of one of the model files."""
  return str(data_dir('xml') / filename)


def workspace_point(radius, angle, z):
  """Returns the world point at `radius` (m) and `angle` (rad, from -X towards +Y) from the base axis, at height z (m)."""
  return np.array([BASE_XY[0] - radius * math.cos(angle), BASE_XY[1] + radius * math.sin(angle), z])


def workspace_text():
  """Returns a one-line description of the top-down workspace, for error messages."""
  return (f'{WORKSPACE_RADIUS[0]:g}-{WORKSPACE_RADIUS[1]:g} m from the base axis at'
          f' ({BASE_XY[0]:g}, {BASE_XY[1]:g}), within {WORKSPACE_ANGLE:g} rad of -X,'
          f' tool point {WORKSPACE_HEIGHT[0]:g}-{WORKSPACE_HEIGHT[1]:g} m above the floor')


def get_model_and_assets():
  """Returns the scene's MJCF (robot included) as one XML string, and its assets."""
  root = load_scene()
  return root.to_xml_string(), root.get_assets()


def load_scene():
  """Returns a fresh, editable `mjcf.RootElement` of the scene."""
  return mjcf.from_path(xml_path(SCENE_XML))


@functools.lru_cache(maxsize=None)
def _scene():
  """The scene as parsed once, for reading facts; never edited."""
  return load_scene()


def inherited_value(element, attribute):
  """Returns `attribute` of `element`, which names its default class, as MuJoCo compiles
  it: its own value, else its class's, else that of the nearest enclosing class that sets it."""
  value = getattr(element, attribute)
  dclass = element.dclass
  while value is None and dclass is not None and dclass.tag == 'default':
    value = getattr(getattr(dclass, element.tag), attribute)
    dclass = dclass.parent
  return value


def _floats(values):
  """Returns `values` as a tuple of Python floats."""
  return tuple(float(value) for value in values)


# Facts of the scene, read from its XML once, on import (every task reads the XML when it
# loads anyway); tests/test_model.py holds each to the compiled model.
ARM_KP = float(inherited_value(_scene().find('actuator', ARM_ACTUATORS[0]), 'kp'))  # N m/rad, each arm servo's
FINGER_KP = float(inherited_value(_scene().find('actuator', FINGER_ACTUATORS[0]), 'kp'))  # N/m
# The finger pads' sliding, torsional (m) and rolling (m) friction, and their contacts' condim.
PAD_FRICTION = _floats(inherited_value(_scene().find('geom', FINGER_GEOMS[0]), 'friction'))
PAD_CONDIM = int(inherited_value(_scene().find('geom', FINGER_GEOMS[0]), 'condim'))
# The object's sliding, torsional (m) and rolling (m) friction coefficients.
OBJECT_FRICTION = _floats(_scene().find('geom', OBJECT_GEOM).friction)
OBJECT_DENSITY = float(_scene().find('geom', OBJECT_GEOM).density)  # kg/m^3
OBJECT_CONDIM = int(_scene().find('geom', OBJECT_GEOM).condim)  # of its contacts
BASE_XY = _floats(_scene().find('body', ROBOT_ROOT_BODY).pos[:2])  # m, the pedestal's axis
GOAL_XY = _floats(_scene().find('site', GOAL_SITE).pos[:2])  # m, the goal site on the floor
FLOOR_HALF_EXTENT = float(_scene().find('geom', FLOOR_GEOM).size[0])  # m, in x and in y


def default_object_half():
  """Returns the scene object's half-size (m) as the XML gives it."""
  return float(_scene().find('geom', OBJECT_GEOM).size[0])


def finger_travel_max():
  """Returns each finger's mechanical travel (m): the upper end of its joint range."""
  return float(_scene().find('joint', FINGER_JOINTS[0]).dclass.joint.range[1])


@functools.lru_cache(maxsize=None)
def scene_names():
  """Returns every name of the scene's bodies, geoms, sites, joints, cameras and equality constraints."""
  root = _scene()
  return frozenset(element.name for kind in ('body', 'geom', 'site', 'joint', 'camera', 'equality')
                   for element in root.find_all(kind) if element.name)
