"""Which of the scene's geoms touch now, from MuJoCo's contact list.

Loops over the contacts' geom pairs as plain ints: with the 4 to 16 contacts of these
scenes they take a third of the time numpy's masks over `data.contact` take. Reading
`data.contact` at all costs more than the loop; `contact_reach` says when two geoms are too
far apart for the list to hold a contact of theirs, so that it need not be read.
"""

import math

import mujoco

REACH_SLACK = 1.01  # the reach is widened by 1%: no rounding can put a contact beyond it


def pad_contacts(data, target, pads):
  """Returns (left touches, right touches, deepest penetration in m) of the pad geoms `pads`
  (left, right) against geom `target`, from the contacts of `data` (a `mujoco.MjData`).

  The distances are read only once a pad touches.
  """
  contact = data.contact
  left_pad, right_pad = pads
  left = right = False
  depth = 0.0
  distances = None
  for index, (first, second) in enumerate(contact.geom.tolist()):
    other = second if first == target else first if second == target else None
    if other == left_pad:
      left = True
    elif other == right_pad:
      right = True
    else:
      continue
    if distances is None:
      distances = contact.dist.tolist()
    if -distances[index] > depth:
      depth = -distances[index]
  return left, right, depth


def pads_touching(data, target, pads):
  """Returns (left, right): whether each of the pad geoms `pads` touches geom `target`, from
  the contacts of `data` (a `mujoco.MjData`)."""
  left_pad, right_pad = pads
  left = right = False
  for first, second in data.contact.geom.tolist():
    other = second if first == target else first if second == target else None
    if other == left_pad:
      left = True
    elif other == right_pad:
      right = True
  return left, right


def obstacle_contacts(data, obstacles, movers):
  """Returns the (obstacle geom, other geom) ids of the contacts of `data` (a
  `mujoco.MjData`) between a geom of `obstacles` and one of `movers` (each a collection of
  geom ids)."""
  touching = []
  count = data.ncon
  if not count or not obstacles:
    return touching
  for first, second in data.contact.geom[:count].tolist():
    for obstacle, other in ((first, second), (second, first)):
      if obstacle in obstacles and other in movers:
        touching.append((obstacle, other))
  return touching


def contact_reach(model, first, second):
  """Returns how far apart (m) the centres of geoms `first` and `second` of `model` (a
  `mujoco.MjModel`) may be while MuJoCo can still report a contact between them: their
  bounding radii (`geom_rbound`, about each geom's frame) and `largest_margin`, widened by
  REACH_SLACK; inf for a geom without a bounding radius (a plane or a height field), which
  can touch from anywhere.

  Each geom lies within its bounding sphere and a contact is made only between surfaces
  closer than its margin, so geoms whose centres lie farther apart than this touch
  nowhere, whichever of MuJoCo's collision functions would test them.
  """
  radii = float(model.geom_rbound[first]), float(model.geom_rbound[second])
  if min(radii) <= 0.0:
    return math.inf
  return (sum(radii) + largest_margin(model)) * REACH_SLACK


def largest_margin(model):
  """Returns the largest margin (m) a contact of `model` (a `mujoco.MjModel`) can have: of
  its geoms, its explicit pairs and, where the override flag is on, the override's."""
  margins = [0.0, *model.geom_margin.tolist(), *model.pair_margin.tolist()]
  if model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_OVERRIDE:
    margins.append(float(model.opt.o_margin))
  return max(margins)
