"""The kinematic stand-in for the physics that the state machine's tests run on
(tests/test_fsm.py, tests/test_follower.py).

The stand-in's tool point is where the machine last commanded it, its fingers open
as commanded at once, and a held object moves with the tool: every transition can
be counted to the control step, without MuJoCo's dynamics in the way.
"""

import numpy as np

from cx4_suite import fsm

DT = 0.02  # s
START = np.array([0.18, 0.15, 0.20])  # m, the tool point at the start
OBJECT = np.array([0.18, 0.30, 0.0075])  # m
GOAL = np.array([0.18, 0.0, 0.0])  # m
HALF = 0.0075  # m
OPEN = 0.012  # m


class KinematicPhysics:
  """The accessors the machine reads, with a tool that is exactly where it was commanded."""

  def __init__(self):
    self.tool = START.copy()
    self.object = OBJECT.copy()
    self.goal = GOAL.copy()
    self.opening = OPEN
    self.contacts = (False, False)
    self.between = True
    self.penetration = 0.0
    self.pad_half_thickness = 0.006
    self.held = False
    self.follows = True  # whether a held object rises with the tool
    self.speed = 0.0  # m/s, the object's

  def apply(self, command):
    offset = self.object - self.tool
    if command.solve:
      self.tool = np.array(command.position, dtype=float)
    self.opening = command.gripper_opening
    if command.activate_weld:
      self.held = True
    if command.release_weld:
      self.held = False
    squeezed = self.contacts == (True, True) and command.gripper_opening < OPEN
    if (self.held or squeezed) and self.follows:
      self.object = self.tool + offset

  def end_effector_position(self):
    return self.tool.copy()

  def object_position(self, name=None):
    return self.object.copy()

  def goal_position(self, name=None):
    return self.goal.copy()

  def object_speed(self, name=None):
    return self.speed

  def object_half_size(self, name=None):
    return HALF

  def finger_opening(self):
    return self.opening

  def finger_contacts(self, name=None):
    return self.contacts

  def object_between_fingers(self, name=None):
    return self.between

  def pad_contacts(self, name=None):
    return (*self.contacts, self.penetration)

  def finger_penetration(self, name=None):
    return self.penetration

  def finger_axis(self):
    return np.array([0.0, 1.0, 0.0])

  def object_rotation(self, name=None):
    return np.eye(3)


def new_machine(**params):
  """Returns a machine of `params` reset on a new stand-in, and the stand-in."""
  machine = fsm.Machine(fsm.PickPlaceParams(**params), DT)
  physics = KinematicPhysics()
  machine.reset(physics, OPEN)
  return machine, physics
