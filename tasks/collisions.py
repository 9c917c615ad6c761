"""An episode's contacts between an obstacle and the robot or an object."""

from cx4_suite import failures


class ObstacleWatch:
  """Counts the control steps in which an obstacle is touched, and keeps the first contact."""

  def __init__(self):
    self.steps = 0  # control steps with a contact
    self.first = None  # (obstacle geom, other geom, state, time in s) of the first contact

  def reset(self):
    """Starts a new episode: no contact yet."""
    self.steps, self.first = 0, None

  @property
  def collided(self):
    """Whether an obstacle has been touched this episode."""
    return self.first is not None

  def step(self, physics, state):
    """Looks for contacts after a control step, the task in `state` (None for none)."""
    touching = physics.obstacle_contacts()
    if not touching:
      return
    self.steps += 1
    if self.first is None:
      obstacle, other = touching[0]
      self.first = (physics.model.id2name(obstacle, 'geom'),
                    physics.model.id2name(other, 'geom'), state, physics.time())

  def reason(self):
    """The failure reason of the first contact ('' without one)."""
    if self.first is None:
      return ''
    obstacle, other, state, time = self.first
    where = f' in {state}' if state is not None else ''
    return failures.reason(
        failures.COLLISION, f'{other} touched obstacle {obstacle!r}{where} at {time:.2f} s'
                            f' ({self.steps} control steps in contact)')
