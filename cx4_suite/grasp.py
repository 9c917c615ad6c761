"""How the gripper holds the object: the chapter's weld, or a real friction grasp.

A grasp strategy answers the state machine's questions about holding: when the
closed fingers hold the object, whether the weld should switch on, where the
fingers should face, and whether a carried object is still held. The machine
itself has no weld or friction branches.
"""

import numpy as np

from cx4_suite import failures

HOLD_TIMEOUT = 0.5  # s a friction GRASP may wait, after closing, for the fingers to hold
STALL_SPEED = 1e-3  # m/s: fingers slower than this have stalled
MIN_HOLD_OPENING = 5e-4  # m: fingers stalled wider than this are blocked by the object


class Grasp:
  """How the gripper holds one object, `object_name` (None: the scene's default object).

  The defaults are a grasp that holds as soon as the fingers close and never
  loses what it holds; the strategies below refine them.
  """

  name = ''
  welds = False  # whether the object's weld switches on when the grasp closes, off at release
  can_lose = False  # whether `lost` can find a carried object no longer held
  hold_timeout = 0.0  # s GRASP may wait, after closing, for the fingers to hold

  def __init__(self, object_name=None):
    self.object_name = object_name

  def reset(self, physics):
    """Starts a new episode."""
    del physics

  def finger_axis(self, physics):
    """Returns the world direction the fingers should separate along, or None for any."""
    del physics
    return None

  def holding(self, physics, control_timestep):
    """Returns whether the closed fingers hold the object; called every GRASP step."""
    del physics, control_timestep
    return True

  def missed(self, physics):
    """Returns why the grasp did not hold, once the hold timeout has passed."""
    del physics
    return failures.reason(failures.GRASP_MISSED, f'the {self.name} grasp did not close')

  def lost(self, physics):
    """Returns why a carried object is no longer held, or None while it is."""
    del physics
    return None


class WeldGrasp(Grasp):
  """The chapter's grasp: close the fingers, then weld the object to the gripper."""

  name = 'weld'
  welds = True


class FrictionGrasp(Grasp):
  """A real grasp: the pads squeeze two opposite faces of the cube; no weld anywhere.

  The closed fingers hold once both pads touch the object, or once they stall
  short of closing (the object blocks them); a carried object is lost when it
  leaves the space between the pads or a pad sinks into it by more than half its own
  thickness (soft contacts let a squeezing pad sink a few mm; 4 mm was seen in grasps
  that held).
  """

  name = 'friction'
  hold_timeout = HOLD_TIMEOUT
  can_lose = True

  def __init__(self, object_name=None):
    super().__init__(object_name)
    self._last_opening = None

  def reset(self, physics):
    del physics
    self._last_opening = None

  def finger_axis(self, physics):
    """Returns the object's horizontal face normal closest to the current finger axis.

    Squeezing along it puts the finger pads flat on two opposite faces of the cube.
    """
    finger = physics.finger_axis()
    rotation = physics.object_rotation(self.object_name)
    candidates = [sign * rotation[:, i] for i in (0, 1) for sign in (1.0, -1.0)]
    best = max(candidates, key=lambda axis: float(np.dot(axis, finger)))
    best[2] = 0.0
    return best / np.linalg.norm(best)

  def holding(self, physics, control_timestep):
    opening = physics.finger_opening()
    stalled = (self._last_opening is not None
               and abs(opening - self._last_opening) < STALL_SPEED * control_timestep)
    self._last_opening = opening
    left, right, _ = physics.pad_contacts(self.object_name)
    return (left and right) or (stalled and opening > MIN_HOLD_OPENING)

  def missed(self, physics):
    left, right = physics.finger_contacts(self.object_name)
    return failures.reason(
        failures.GRASP_MISSED, f'the fingers do not hold the object (opening'
                               f' {physics.finger_opening() * 1000:.1f} mm, contact left'
                               f' {left}, right {right})')

  def lost(self, physics):
    name = self.object_name
    if not physics.object_between_fingers(name):
      return failures.reason(failures.DROPPED, f'the object left the grasp at'
                             f' {np.round(physics.object_position(name), 4).tolist()} m')
    depth, allowed = physics.finger_penetration(name), physics.pad_half_thickness
    if depth > allowed:
      return failures.reason(
          failures.FINGERS_IN_OBJECT, f'a finger pad is {depth * 1000:.1f} mm inside the object'
                                      f' (allowed {allowed * 1000:g} mm, half the pad\'s'
                                      ' thickness)')
    return None


GRASPS = {strategy.name: strategy for strategy in (WeldGrasp, FrictionGrasp)}


def make(name, object_name=None):
  """Returns a new grasp strategy of the name in `GRASPS` for object `object_name`."""
  return GRASPS[name](object_name)
