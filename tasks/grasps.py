"""The scene each grasp is made for: the cube's size, the grasp height, the pads' squeeze,
their contacts and the contact solver.

The weld grasp (the chapter's) carries `pick_place`'s 1.5 cm cube with the pads' contacts
as the XML gives them. The friction grasp carries `pick_place_friction`'s 4.6 cm cube,
squeezed at its centre: it needs 2 mm more than the fully closed gap (so each finger can
press 1 mm into the object's side: kp x 1 mm, 0.2 N per finger at the model's finger kp of
200 N/m, 0.18 N measured as the soft contact lets the pad in a little; the 4.6 cm cube,
3 mm at 1000 N/m, is squeezed with 2.4 N) and 2 mm less than the open gap (about ten times
the lateral tracking error at the grasp, so the pads pass around the object).
"""

from cx4_suite import composers
from cx4_suite import fsm
from cx4_suite import model

FRICTION_CONTACTS = dict(torsional_friction=0.02, condim=4)  # pads hold against twisting
FRICTION_SOLVER = dict(cone='elliptic', impratio=10.0)  # stiff friction, no creep
WELD_CONTACTS = dict(torsional_friction=model.PAD_FRICTION[1], condim=model.PAD_CONDIM)
# The friction grasp's scene and grasp height: a 4.6 cm cube squeezed at its centre.
FRICTION_SETTINGS = dict(object_half=0.023, grasp_height=0.0, finger_kp=1000.0, friction=1.5)


def settings(grasp):
  """Returns the object half-size (m), grasp height (m), finger kp (N/m) and pad friction of
  a `grasp` task: `pick_place`'s defaults, or `pick_place_friction`'s."""
  if grasp == 'friction':
    return dict(FRICTION_SETTINGS)
  return dict(object_half=composers.CHAPTER_OBJECT_HALF,
              grasp_height=fsm.PickPlaceParams().grasp_height, finger_kp=model.FINGER_KP,
              friction=model.PAD_FRICTION[0])


def pad_contacts(grasp):
  """Returns the pads' torsional friction and condim under `grasp`."""
  return FRICTION_CONTACTS if grasp == 'friction' else WELD_CONTACTS


def object_half(grasp):
  """Returns the half-size (m) of the cube a `grasp` task carries."""
  return settings(grasp)['object_half']


def object_contacts(grasp):
  """Returns the `add_object` contact arguments that make an added cube grip as the scene's
  object does under `grasp` (friction triple, condim)."""
  contacts = pad_contacts(grasp)
  return dict(friction=(settings(grasp)['friction'], contacts['torsional_friction'],
                        model.OBJECT_FRICTION[2]), condim=contacts['condim'])
