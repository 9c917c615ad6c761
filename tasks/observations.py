"""An agent's observations as one new array a step, laid out once and read in one take.

Copying about fourteen small arrays from the physics one by one and sorting their
dict by name every step cost the agent's step as much as its reward, its
termination and its action together. `Layout` fixes, once, where each observation
lies in one float64 array: the entries read straight from MuJoCo's data are
gathered by one `take` from a float64 view of mjData's buffer (`physics.buffer`, a
`data_buffer.DataBuffer`), which also makes the step's new array; the task writes the
entries it computes in one slice assignment after them; and the observation dict is the
array's views under their names, in the alphabetical order every flattening keeps. Every
step's arrays are new (the views of a new array), so an observation kept by the agent
never changes under it. The same take reads what the step's grasp facts are made of
(`physics.grasp_state_of`), and the tool's velocity is worked out from the entries it
reads (`spatial.point_velocity`), not asked of MuJoCo a call of its own.
"""

import numpy as np

from cx4_suite import grasp_reader
from cx4_suite import spatial


class Layout:
  """Where each observation lies in a step's one float64 array.

  `read` entries come first, gathered from a `data_buffer.DataBuffer`'s indices; `computed`
  entries follow, in the order the task gives their values. An entry named None is
  read but not observed (a value the computed ones need).
  """

  def __init__(self, read, computed):
    """`read`: (name or None, buffer indices) pairs; `computed`: (name, size) pairs.

    Raises:
      ValueError: for a name given twice, or a computed entry of no size.
    """
    names = [name for name, _ in read if name is not None] + [name for name, _ in computed]
    if len(set(names)) != len(names):
      raise ValueError(f'every observation is named once; got {names}')
    if any(size < 1 for _, size in computed):
      raise ValueError(f'every computed observation has a size; got {list(computed)}')
    slices, offset = {}, 0
    for name, size in [(name, len(indices)) for name, indices in read] + list(computed):
      if name is not None:
        slices[name] = slice(offset, offset + size)
      offset += size
    self.indices = np.array([index for _, indices in read for index in indices]
                            + [0] * (offset - sum(len(indices) for _, indices in read)),
                            dtype=np.intp)
    self.computed_start = offset - sum(size for _, size in computed)
    self.names = tuple(sorted(names))
    self._parts = tuple((name, slices[name]) for name in self.names)

  def read(self, buffer):
    """Returns the step's new array: the read entries gathered from `buffer` (a
    `data_buffer.DataBuffer`), the computed ones still to be written."""
    return buffer.take(self.indices)

  def observation(self, values, computed):
    """Writes the `computed` values (floats, in the layout's order) into the step's array
    `values` and returns the observation dict: its views, by name in alphabetical order."""
    values[self.computed_start:] = computed
    return {name: values[part] for name, part in self._parts}


FLAG_SIZES = {'weld_active': 1, 'finger_contacts': 2}  # a grasp's observed flags
_VELOCITY = slice(grasp_reader.READ_SIZE, grasp_reader.READ_SIZE + 6)  # the tool body's cvel
_CENTRE = slice(grasp_reader.READ_SIZE + 6, grasp_reader.READ_SIZE + 9)  # its tree's centre


class PickPlaceObservations:
  """The agent pick-and-place's observations, of the object whose turn it is.

  The robot (joint positions and velocities, the tool point's position and velocity,
  the fingers' horizontal axis and opening), the object (its centre, its orientation,
  the tool point to it, it to its goal), the goal's floor position, the grasp's `flag`
  (FLAG_SIZES), the action mode's observations (`action_sizes`, (name, size) pairs) and
  the task's `more_sizes` ((name, size) pairs, e.g. a sequence's `objects_placed`). Made
  for one physics' data: `views` is the `physics.views` it reads, which a reload replaces.
  """

  def __init__(self, physics, flag, action_sizes, more_sizes=()):
    self.views = physics.views
    self._buffer = physics.buffer
    self._grasp_indices = physics.grasp_indices
    tool_body = int(physics.model.site_bodyid[physics.end_effector_id])
    self._velocity_indices = (physics.buffer.row('cvel', tool_body) + physics.buffer.row(
        'subtree_com', int(physics.model.body_rootid[tool_body])))
    self._object_ids = physics.object_ids
    self._finger_axis = self._buffer.indices_of(self.views.finger_axis[:2])
    self._computed = (('end_effector_velocity', 3), ('finger_opening', 1), ('goal_xy', 2),
                      ('gripper_to_object', 3), ('object_to_goal', 3), (flag, FLAG_SIZES[flag]),
                      *action_sizes, *more_sizes)
    self._layouts = {}  # object name -> its `Layout`

  def _layout(self, name):
    """Returns the `Layout` of the observations of object `name` (None: the scene's)."""
    layout = self._layouts.get(name)
    if layout is None:
      buffer, views, ids = self._buffer, self.views, self._object_ids(name)
      # First what the grasp facts are made of, then the tool body's velocity and its
      # tree's centre of mass, which the tool point's velocity is worked out from.
      layout = self._layouts[name] = Layout(
          read=((None, self._grasp_indices(name).tolist()), (None, self._velocity_indices),
                ('end_effector_position', buffer.indices_of(views.end_effector_position)),
                ('object_position', buffer.row('site_xpos', ids.site)),
                ('finger_axis', self._finger_axis),
                ('joint_positions', buffer.indices_of(views.joint_positions)),
                ('joint_velocities', buffer.indices_of(views.joint_velocities)),
                ('object_orientation', buffer.row('xquat', ids.body))),
          computed=self._computed)
    return layout

  def read(self, name):
    """Returns (the step's new array, its entries as floats) of the observations of object
    `name` (None: the scene's): the floats open with the entries of
    `physics.grasp_indices(name)`, for `physics.grasp_state_of`."""
    layout = self._layout(name)
    values = layout.read(self._buffer)
    return values, values.tolist()

  def observe(self, facts, values, floats, goal, opening, flags, action_values,
              more_values=()):
    """Returns the observation dict of the step whose `read` of object `facts.name` gave
    `values` and `floats`, its `facts` (a `manipulation.StepFacts`: the object's centre and
    the tool point, m) made of them, its `goal` (m, three floats: the goal's floor position,
    or the top of the object it goes on), the fingers' `opening` (m), the grasp's `flags`,
    the action mode's `action_values` and the task's `more_values` (floats)."""
    ex, ey, ez = facts.tool
    ox, oy, oz = facts.object
    gx, gy, gz = goal
    vx, vy, vz = spatial.point_velocity(floats[_VELOCITY], facts.tool, floats[_CENTRE])
    return self._layouts[facts.name].observation(
        values, [vx, vy, vz, opening, gx, gy, ox - ex, oy - ey, oz - ez, gx - ox, gy - oy,
                 gz - oz, *flags, *action_values, *more_values])
