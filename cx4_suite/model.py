"""The CX4 A601C model files and the facts about them that code relies on."""

import importlib.resources
import math
import pathlib

import numpy as np
from dm_control import mjcf

ROBOT_XML = 'cx4_a601c.xml'
SCENE_XML = 'cx4_a601c_simulation.xml'

ARM_JOINTS = tuple(f'joint_j{i}' for i in range(1, 7))
ARM_ACTUATORS = tuple(f'pos_j{i}' for i in range(1, 7))
FINGER_JOINTS = ('joint_left_finger', 'joint_right_finger')
FINGER_ACTUATORS = ('pos_gripper_left', 'pos_gripper_right')
FINGER_BODIES = ('left_finger', 'right_finger')
FINGER_GEOMS = ('left_finger_geom', 'right_finger_geom')

END_EFFECTOR_SITE = 'end_effector'
GRIPPER_BODY = 'gripper_mount'
OBJECT_BODY = 'target_object'
OBJECT_GEOM = 'object_geom'
OBJECT_SITE = 'object_center'
GOAL_SITE = 'goal_position'
WELD_ID = 0

START_POSE = (0.0, 0.52, 0.26, 0.0, 0.79, 0.0)  # rad, the chapter's start pose
FINGER_TRAVEL_MAX = 0.03  # m, mechanical travel of each finger
FINGER_HALF_THICKNESS = 0.006  # m
CLOSED_GAP = 0.040  # m, net gap between the finger pads at opening 0
DEFAULT_OBJECT_HALF = 0.02  # m
FLOOR_HALF_EXTENT = 1.5  # m, the floor plane spans [-1.5, 1.5] in x and y
TOOL_AXIS_LOCAL = (-1.0, 0.0, 0.0)  # the tool axis in the end_effector site's frame
TOP_DOWN_AXIS = (0.0, 0.0, -1.0)  # the world direction of a top-down tool

# Where a top-down tool reaches from the floor up to 0.16 m, starting the IK from
# START_POSE: a ring sector around the base axis, in front of the arm (-X). Nearer
# the base the forearm stands vertical over the tool and the wrist is singular
# (joint_j5 = 0); farther out the floor is out of reach.
BASE_XY = (0.48, 0.15)  # m, the pedestal's axis
WORKSPACE_RADIUS = (0.30, 0.37)  # m from the base axis
WORKSPACE_ANGLE = 1.0  # rad either side of -X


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


def xml_path(filename=SCENE_XML):
  """Returns the path of one of the model files."""
  return str(data_dir('xml') / filename)


def workspace_point(radius, angle, z):
  """Returns the world point at `radius` (m) and `angle` (rad, from -X towards +Y) from the base axis, at height z (m)."""
  return np.array([BASE_XY[0] - radius * math.cos(angle), BASE_XY[1] + radius * math.sin(angle), z])


def get_model_and_assets():
  """Returns the scene's MJCF (robot included) as one XML string, and its assets."""
  root = load_scene()
  return root.to_xml_string(), root.get_assets()


def load_scene():
  """Returns a fresh, editable `mjcf.RootElement` of the scene."""
  return mjcf.from_path(xml_path(SCENE_XML))
