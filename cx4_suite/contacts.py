"""Which of the scene's geoms touch now, from MuJoCo's contact list.

Loops over the contacts' geom pairs as plain ints: with the 4 to 16 contacts of these
scenes they take a third of the time numpy's masks over `data.contact` take.
"""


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
