"""The `Physics` of the cx4 domain: named accessors over the CX4 A601C scene.

Names are resolved to ids and addresses once, when the physics is (re)loaded,
and the accessors read through numpy views of MuJoCo's own arrays made at the
same time: dm_control's named indexing and its `physics.data` attribute lookups
cost microseconds each, and the accessors run several times per control step.
Every accessor returns a copy, never a view.
"""

import collections
import copy
import threading
from typing import NamedTuple

import numpy as np

import mujoco
from dm_control import mujoco as dm_mujoco
from dm_control.mujoco import wrapper

from cx4_suite import _dm_control
from cx4_suite import composers as composers_lib
from cx4_suite import contacts
from cx4_suite import data_buffer
from cx4_suite import errors
from cx4_suite import grasp_reader
from cx4_suite import model
from cx4_suite import variation as variation_lib


class Views(NamedTuple):
  """Live numpy views of the quantities the per-step code reads, named as the accessors.

  Read them, never write them; they follow the simulation and stay valid until
  the physics is reloaded. The accessors of `Physics` return copies of the same.
  """
  joint_positions: np.ndarray
  joint_velocities: np.ndarray
  end_effector_position: np.ndarray
  object_position: np.ndarray
  object_quaternion: np.ndarray
  goal_position: np.ndarray
  arm_joint_positions: np.ndarray
  arm_joint_velocities: np.ndarray
  site_positions: np.ndarray  # every site's world position (m), a row a site id
  finger_axis: np.ndarray  # the world direction the fingers separate along (the tool site's Z)


class ObjectIds(NamedTuple):
  """Where a free object's quantities live in the model and the data."""
  body: int
  geom: int
  site: int
  weld: int  # its grasp weld's equality id
  dof: int  # its free joint's first dof address
  qpos: int  # its free joint's first qpos address


class Physics(dm_mujoco.Physics):
  """CX4 A601C scene physics with accessors named after the model's parts.

  A copy (deepcopy or pickle) continues exactly as the original would: it keeps
  the environment's `legacy_step` setting and every computed quantity of the
  data, which dm_control's own unpickling recomputes with the actuators off.

  `variation` is the `variation.Variation` of the composers it was built from
  (`build_physics`): what of the scene each episode draws anew.

  One class of named accessors, as a dm_control domain's `Physics` is: its length is
  their number (about forty, a few lines each), with the ids they read resolved in three
  methods at each reload and kept as attributes (`end_effector_id`, `arm_qpos_adr`, ...)
  that the solvers, actions and checks take.
  """

  variation = variation_lib.Variation()

  def __getstate__(self):
    return self.data, self.legacy_step

  def __setstate__(self, state):
    data, legacy_step = state
    computed = copy.copy(data.ptr)
    super().__setstate__(data)
    mujoco.mj_copyData(self.data.ptr, self.model.ptr, computed)
    self.legacy_step = legacy_step

  def _reload_from_data(self, data):
    super()._reload_from_data(data)
    self._resolve_robot()
    self._resolve_scene()
    self._cache_views()

  def _id(self, kind, name):
    return mujoco.mj_name2id(self.model.ptr, kind, name)

  def _resolve_robot(self):
    """Finds the arm's and the gripper's ids and addresses, and the facts of the pads."""
    raw, obj = self.model.ptr, mujoco.mjtObj
    self.end_effector_id = self._id(obj.mjOBJ_SITE, model.END_EFFECTOR_SITE)
    self.gripper_body_id = self._id(obj.mjOBJ_BODY, model.GRIPPER_BODY)
    self.finger_body_ids = [self._id(obj.mjOBJ_BODY, n) for n in model.FINGER_BODIES]
    self.finger_geom_ids = [self._id(obj.mjOBJ_GEOM, n) for n in model.FINGER_GEOMS]
    self.palm_geom_id = self._id(obj.mjOBJ_GEOM, model.PALM_GEOM)
    self.home_key_id = self._id(obj.mjOBJ_KEY, model.HOME_KEY)
    self._arm_joints = [self._id(obj.mjOBJ_JOINT, n) for n in model.ARM_JOINTS]
    self._finger_joints = [self._id(obj.mjOBJ_JOINT, n) for n in model.FINGER_JOINTS]
    self.arm_qpos_adr = np.array([raw.jnt_qposadr[j] for j in self._arm_joints])
    self.arm_dof_adr = np.array([raw.jnt_dofadr[j] for j in self._arm_joints])
    self.finger_qpos_adr = np.array([raw.jnt_qposadr[j] for j in self._finger_joints])
    self.arm_actuator_ids = [self._id(obj.mjOBJ_ACTUATOR, n) for n in model.ARM_ACTUATORS]
    self.finger_actuator_ids = [self._id(obj.mjOBJ_ACTUATOR, n) for n in model.FINGER_ACTUATORS]
    self._read_joint_ranges()
    # The finger pads' extent along the tool axis, in the gripper frame: a finger
    # body sits directly in gripper_mount, its pad geom centred on it.
    left_body, left_geom = self.finger_body_ids[0], self.finger_geom_ids[0]
    pad_centre = raw.body_pos[left_body][0] + raw.geom_pos[left_geom][0]
    pad_half_length = raw.geom_size[left_geom][0]
    self.pad_span = (pad_centre - pad_half_length, pad_centre + pad_half_length)
    self.pad_half_width = float(raw.geom_size[left_geom][1])
    self.pad_half_thickness = float(raw.geom_size[left_geom][2])
    robot = self._id(obj.mjOBJ_BODY, model.ROBOT_ROOT_BODY)
    self.robot_geom_ids = frozenset(
        int(g) for g in np.flatnonzero(raw.body_rootid[raw.geom_bodyid] == robot))

  def _read_joint_ranges(self):
    """Reads the arm's and the fingers' joint ranges from the model."""
    raw = self.model.ptr
    self.arm_joint_range = raw.jnt_range[self._arm_joints].copy()
    self.finger_joint_range = raw.jnt_range[self._finger_joints].copy()

  def _resolve_scene(self):
    """Finds every object's and goal's ids, the scene's own first, through one table each."""
    obj = mujoco.mjtObj
    self._objects = {name: self._object_ids(name) for name in
                     (model.OBJECT_BODY,) + self._listed(composers_lib.OBJECTS_TEXT)}
    self._goals = {name: self._id(obj.mjOBJ_SITE, name)
                   for name in (model.GOAL_SITE,) + self._listed(composers_lib.GOALS_TEXT)}
    self._object_names, self._goal_names = tuple(self._objects), tuple(self._goals)
    # None names the scene's own object and goal, as a plan's primitives do.
    self._objects[None] = self._objects[model.OBJECT_BODY]
    self._goals[None] = self._goals[model.GOAL_SITE]
    self.object_geom_ids = frozenset(ids.geom for ids in self._objects.values())
    self.obstacle_geom_ids = tuple(self._id(obj.mjOBJ_GEOM, name) for name in self._listed(
        composers_lib.OBSTACLES_TEXT))
    self._starts = model.parse_starts(' '.join(self._listed(composers_lib.STARTS_TEXT)))
    self._body_ids = {}

  def _object_ids(self, name):
    """Returns the `ObjectIds` of object `name`, found by its parts' names."""
    raw, obj = self.model.ptr, mujoco.mjtObj
    parts = model.object_parts(name)
    body = self._id(obj.mjOBJ_BODY, parts.body)
    joint = raw.body_jntadr[body]
    return ObjectIds(body, self._id(obj.mjOBJ_GEOM, parts.geom),
                     self._id(obj.mjOBJ_SITE, parts.site),
                     self._id(obj.mjOBJ_EQUALITY, parts.weld), int(raw.jnt_dofadr[joint]),
                     int(raw.jnt_qposadr[joint]))

  def reset(self, keyframe_id=None):
    """As dm_control's `reset`, refusing a freed physics (`_dm_control.check_not_freed`)."""
    _dm_control.check_not_freed(self)
    super().reset(keyframe_id)

  def step(self, nstep=1):
    """Advances the physics by `nstep` steps, as dm_control's `Physics.step` does
    (`cx4_suite._dm_control.checked_stepper`), at a fraction of its per-step cost."""
    self._checked_step(nstep, self.legacy_step)

  def _cache_views(self):
    """Keeps views of the arrays the accessors read; valid until the next reload."""
    raw_data = self.data.ptr
    self._raw_model, self._raw_data = self.model.ptr, raw_data
    self._checked_step = _dm_control.checked_stepper(self)
    arm, fingers = self.arm_qpos_adr, self.finger_qpos_adr
    robot = np.concatenate([arm, fingers])
    actuators = self.arm_actuator_ids + self.finger_actuator_ids
    if (robot.tolist() != list(range(len(robot))) or np.any(np.diff(self.arm_dof_adr) != 1)
        or actuators != list(range(actuators[0], actuators[0] + len(actuators)))):
      raise ValueError(f'the arm and finger joints must lead qpos and qvel, and their'
                       f' actuators be contiguous; got qpos {robot}, actuators {actuators}')
    self._arm_qpos = raw_data.qpos[arm[0]:arm[-1] + 1]
    self._arm_qvel = raw_data.qvel[self.arm_dof_adr[0]:self.arm_dof_adr[-1] + 1]
    self._finger_qpos = raw_data.qpos[fingers[0]:fingers[-1] + 1]
    self._site_xpos = raw_data.site_xpos
    self._site_xmat = raw_data.site_xmat
    self._xpos = raw_data.xpos
    self._xmat = raw_data.xmat
    self._xquat = raw_data.xquat
    self._eq_active = raw_data.eq_active
    self._joint_qpos = raw_data.qpos[:len(arm) + len(fingers)]
    self._joint_qvel = raw_data.qvel[:len(arm) + len(fingers)]
    self._arm_ctrl = raw_data.ctrl[self.arm_actuator_ids[0]:self.arm_actuator_ids[-1] + 1]
    self._finger_ctrl = raw_data.ctrl[
        self.finger_actuator_ids[0]:self.finger_actuator_ids[-1] + 1]
    self._robot_ctrl = raw_data.ctrl[actuators[0]:actuators[-1] + 1]
    default = self._objects[None]
    self._goal = raw_data.site_xpos[self._goals[None]]
    self._geom_size = self.model.ptr.geom_size
    self._site_velocity = np.zeros(6)  # mj_objectVelocity's (angular, linear) result
    self._obstacle_movers = self.robot_geom_ids | self.object_geom_ids
    self.buffer = data_buffer.DataBuffer(raw_data)
    self._grasp_reader = grasp_reader.GraspReader(
        self._raw_model, raw_data, self.buffer, grasp_reader.Gripper(
            self.end_effector_id, self.gripper_body_id, tuple(self.finger_body_ids),
            tuple(self.finger_geom_ids), self.pad_span, self.pad_half_width,
            self.pad_half_thickness))
    self.views = Views(
        joint_positions=self._joint_qpos, joint_velocities=self._joint_qvel,
        end_effector_position=raw_data.site_xpos[self.end_effector_id],
        object_position=raw_data.site_xpos[default.site],
        object_quaternion=raw_data.xquat[default.body], goal_position=self._goal,
        arm_joint_positions=self._arm_qpos, arm_joint_velocities=self._arm_qvel,
        site_positions=raw_data.site_xpos,
        finger_axis=raw_data.site_xmat[self.end_effector_id][2::3])

  def _listed(self, text_name):
    """Returns the names in the model's custom text `text_name` (none without it)."""
    raw = self.model.ptr
    text = mujoco.mj_name2id(raw, mujoco.mjtObj.mjOBJ_TEXT, text_name)
    if text < 0:
      return ()
    start, size = raw.text_adr[text], raw.text_size[text]
    return tuple(bytes(raw.text_data[start:start + size - 1]).decode().split())

  def obstacle_contacts(self):
    """Returns the (obstacle geom, other geom) ids of the contacts between an obstacle and
    the robot or an object now."""
    return contacts.obstacle_contacts(self._raw_data, self.obstacle_geom_ids,
                                      self._obstacle_movers)

  def time(self):
    """Returns the simulated time (s)."""
    return self._raw_data.time

  def joint_positions(self):
    """Returns the eight robot joint positions: six arm angles (rad), two fingers (m)."""
    return self._joint_qpos.copy()

  def joint_velocities(self):
    """Returns the eight robot joint velocities (rad/s, m/s)."""
    return self._joint_qvel.copy()

  def arm_joint_positions(self):
    """Returns the six arm joint angles (rad)."""
    return self._arm_qpos.copy()

  def arm_joint_velocities(self):
    """Returns the six arm joint velocities (rad/s)."""
    return self._arm_qvel.copy()

  def finger_opening(self):
    """Returns the mean opening of the two fingers (m)."""
    left, right = self._finger_qpos.tolist()
    return (left + right) / 2

  def finger_gap(self):
    """Returns the net gap between the finger pads (m), measured from the finger bodies."""
    left, right = self.finger_body_ids
    xpos = self._xpos
    r = self._xmat[self.gripper_body_id].tolist()
    dx, dy, dz = (xpos[left] - xpos[right]).tolist()
    return abs(r[2] * dx + r[5] * dy + r[8] * dz) - 2 * self.pad_half_thickness

  def object_names(self):
    """Returns the names of the scene's objects, the default (`target_object`) first."""
    return self._object_names

  def goal_names(self):
    """Returns the names of the scene's goal sites, the default (`goal_position`) first."""
    return self._goal_names

  def object_ids(self, name=None):
    """Returns the `ObjectIds` of object `name` (None: the default object).

    Raises:
      UnknownNameError: for a name that is not an object's, naming the scene's objects.
    """
    try:
      return self._objects[name]
    except KeyError:
      raise errors.UnknownNameError(f'the scene has no object {name!r}; its objects:'
                                    f' {", ".join(self._object_names)}') from None

  def goal_id(self, name=None):
    """Returns the site id of goal `name` (None: the default goal).

    Raises:
      UnknownNameError: for a name that is not a goal's, naming the scene's goals.
    """
    try:
      return self._goals[name]
    except KeyError:
      raise errors.UnknownNameError(f'the scene has no goal {name!r}; its goals:'
                                    f' {", ".join(self._goal_names)}') from None

  def object_between_fingers(self, name=None):
    """Returns whether object `name` (None: the default) overlaps the space between the pads.

    True when the object's centre lies between the pads' planes and the cube
    overlaps the pads' extent along the tool axis and across it.
    """
    ids = self.object_ids(name)
    return self._grasp_reader.between(ids, self._geom_size.item(ids.geom, 0))

  def grasp_state(self, name=None):
    """Returns the `grasp_reader.GraspState` of object `name` now: its centre (m), its speed
    (m/s), the tool point (m), whether it lies between the pads (`object_between_fingers`)
    and which pads touch it (`finger_contacts`), read from the data in one copy."""
    ids = self.object_ids(name)
    return self._grasp_reader.state(ids, self._geom_size.item(ids.geom, 0))

  def grasp_indices(self, name=None):
    """Returns the indices into `buffer` (an integer array) of the entries `grasp_state_of`
    reads of object `name`, for a caller that takes them with entries of its own."""
    return self._grasp_reader.indices(self.object_ids(name))

  def grasp_state_of(self, values, name=None):
    """Returns `grasp_state(name)` from `values`: floats whose first entries are those of
    `grasp_indices(name)`, taken from `buffer` since the physics last stepped."""
    ids = self.object_ids(name)
    return self._grasp_reader.state_of(values, ids, self._geom_size.item(ids.geom, 0))

  def finger_contacts(self, name=None):
    """Returns (left, right): whether each finger pad touches object `name` now."""
    return contacts.pads_touching(self._raw_data, self.object_ids(name).geom,
                                  self.finger_geom_ids)

  def finger_penetration(self, name=None):
    """Returns how deep (m) a finger pad has sunk into object `name`: 0 without contact."""
    return self.pad_contacts(name)[2]

  def pad_contacts(self, name=None):
    """Returns (left touches, right touches, deepest penetration in m) of the finger pads
    against object `name`, in one pass over the contacts."""
    return contacts.pad_contacts(self._raw_data, self.object_ids(name).geom,
                                 self.finger_geom_ids)

  def finger_axis(self):
    """Returns the world direction along which the fingers separate (the site's Z axis)."""
    return self.views.finger_axis.copy()

  def object_rotation(self, name=None):
    """Returns object `name`'s 3x3 rotation matrix in world coordinates."""
    return self._xmat[self.object_ids(name).body].reshape(3, 3).copy()

  def end_effector_position(self):
    """Returns the tool point's world position (m)."""
    return self._site_xpos[self.end_effector_id].copy()

  def end_effector_velocity(self):
    """Returns the tool point's linear velocity in world coordinates (m/s)."""
    velocity = self._site_velocity
    mujoco.mj_objectVelocity(self._raw_model, self._raw_data, mujoco.mjtObj.mjOBJ_SITE,
                             self.end_effector_id, velocity, 0)
    return velocity[3:].copy()

  def tool_axis(self):
    """Returns the world direction the tool points along (the site's -X axis)."""
    return -self._site_xmat[self.end_effector_id][0::3]

  def object_position(self, name=None):
    """Returns the world position (m) of object `name`'s centre (None: the default object)."""
    return self._site_xpos[self.object_ids(name).site].copy()

  def object_quaternion(self, name=None):
    """Returns object `name`'s orientation as a unit quaternion (w, x, y, z)."""
    return self._xquat[self.object_ids(name).body].copy()

  def goal_position(self, name=None):
    """Returns the world position (m) of goal `name` (None: the default goal)."""
    return self._site_xpos[self.goal_id(name)].copy()

  def object_goal_distance(self):
    """Returns the distance from the object centre to the goal (m)."""
    gx, gy, gz = self._goal.tolist()
    ox, oy, oz = self.views.object_position.tolist()
    dx, dy, dz = gx - ox, gy - oy, gz - oz
    return (dx * dx + dy * dy + dz * dz) ** 0.5

  def object_half_size(self, name=None):
    """Returns object `name`'s cube half-size (m)."""
    return self._geom_size.item(self.object_ids(name).geom, 0)

  def set_object_pose(self, position, yaw, name=None):
    """Puts object `name` at `position` (m), turned by `yaw` (rad) about the vertical."""
    _set_free_pose(self.data.qpos, self.object_ids(name).qpos, position, yaw)

  def object_starts(self):
    """Returns {object: the object it starts on} of the objects that do not start on the
    floor (`model.parse_starts`)."""
    return dict(self._starts)

  def object_start(self, name=None):
    """Returns where object `name`'s centre starts (m): its body's place in the model."""
    return self.model.body_pos[self.object_ids(name).body].copy()

  def tower(self, name=None):
    """Returns object `name` and every object that starts on it, or on those, bottom up."""
    tower = [model.object_parts(name).body]
    for below in tower:
      tower += [upper for upper in self._object_names if self._starts.get(upper) == below]
    return tower

  def place_tower(self, name, xy, yaw):
    """Puts object `name` on the floor at `xy` (m), turned by `yaw` (rad), and the objects that
    start on it (`tower`) centred on top of it, turned alike."""
    tower = self.tower(name)
    centres = model.seat({upper: xy for upper in tower},
                         {upper: self.object_half_size(upper) for upper in tower},
                         {upper: self._starts[upper] for upper in tower[1:]})
    for upper in tower:
      self.set_object_pose(centres[upper], yaw, upper)

  def set_goal_position(self, position, name=None):
    """Moves goal site `name` to `position` (m) (a model change: it lasts until set again).

    The site's world position follows at the next kinematics update.
    """
    self.model.site_pos[self.goal_id(name)] = position

  def object_speed(self, name=None):
    """Returns object `name`'s linear speed (m/s)."""
    dof = self.object_ids(name).dof
    vx, vy, vz = self._raw_data.qvel[dof:dof + 3].tolist()
    return (vx * vx + vy * vy + vz * vz) ** 0.5

  def home_arm_pose(self):
    """Returns the six arm joint angles (rad) of the model's "home" keyframe."""
    return self.model.key_qpos[self.home_key_id][self.arm_qpos_adr].copy()

  def body_position(self, name):
    """Returns the world position (m) of body `name`'s frame."""
    return self._xpos[self._body_id(name)].copy()

  def _body_id(self, name):
    if name not in self._body_ids:
      body = mujoco.mj_name2id(self.model.ptr, mujoco.mjtObj.mjOBJ_BODY, name)
      if body < 0:
        raise errors.UnknownNameError(f'the scene has no body {name!r}')
      self._body_ids[name] = body
    return self._body_ids[name]

  def weld_active(self, name=None):
    """Returns whether object `name`'s grasp weld is on."""
    return bool(self._eq_active[self.object_ids(name).weld])

  def activate_weld(self, name=None):
    """Welds object `name` to the gripper in their current relative pose.

    Writes the weld's relpose (eq_data[3:10]: position, then quaternion, of the
    gripper in the object's frame) from the poses at this moment, so switching the
    weld on does not pull the object.
    """
    ids = self.object_ids(name)
    object_rotation = self._xmat[ids.body].reshape(3, 3)
    gripper_rotation = self._xmat[self.gripper_body_id].reshape(3, 3)
    relative_position = object_rotation.T @ (
        self._xpos[self.gripper_body_id] - self._xpos[ids.body])
    relative_quaternion = np.empty(4)
    mujoco.mju_mat2Quat(relative_quaternion,
                        (object_rotation.T @ gripper_rotation).ravel())
    weld = self.model.eq_data[ids.weld]
    weld[3:6] = relative_position
    weld[6:10] = relative_quaternion
    self._eq_active[ids.weld] = 1

  def release_weld(self, name=None):
    """Switches object `name`'s grasp weld off."""
    self._eq_active[self.object_ids(name).weld] = 0

  def release_welds(self):
    """Switches every object's grasp weld off."""
    for name in self._object_names:
      self._eq_active[self._objects[name].weld] = 0

  def set_arm_targets(self, joint_targets):
    """Sets the six arm servos' target angles (rad)."""
    np.copyto(self._arm_ctrl, joint_targets)

  def set_robot_targets(self, targets):
    """Sets the six arm servos' target angles (rad) and the two fingers' target openings
    (m), eight values in one write."""
    self._robot_ctrl[:] = targets

  def set_gripper_opening(self, opening):
    """Sets both fingers' target opening (m)."""
    self._finger_ctrl[:] = opening


def _set_free_pose(qpos, adr, position, yaw):
  """Writes a free joint's pose at qpos address `adr`: `position` (m), `yaw` (rad) about the
  vertical."""
  qpos[adr:adr + 3] = position
  qpos[adr + 3:adr + 7] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]


def build_physics(composers=()):
  """Returns `Physics` of the base scene changed by `composers`, applied in order, with
  the `variation.Variation` of those that vary per episode as its `variation`.

  A scene built again from equal composers (`composers.Composer` values) is not composed
  and compiled again: each physics gets its own copy of the model compiled the first time
  (`COMPILED_SCENES` kept, the least recently built dropped first), which is what
  compiling the same XML again would give.

  Raises:
    InvalidParameterError: if the composed scene does not compile (MuJoCo's reason
      and the composers are named).
  """
  composers = tuple(composers)
  key = _scene_key(composers)
  with _COMPILED_LOCK:  # threads of one process (a Dask worker's) share the scenes kept
    compiled = _COMPILED.get(key) if key is not None else None
    if compiled is not None:
      _COMPILED.move_to_end(key)
  if compiled is None:
    compiled = _compile(composers)
    if key is not None:
      with _COMPILED_LOCK:
        _COMPILED[key] = compiled
        while len(_COMPILED) > COMPILED_SCENES:
          _COMPILED.popitem(last=False)
  mj_model, variation = compiled
  physics = Physics.from_model(copy.copy(mj_model))
  physics.variation = variation
  return physics


COMPILED_SCENES = 64  # compiled scenes `build_physics` keeps, by their composers
_COMPILED = collections.OrderedDict()  # composers -> (dm_control MjModel, Variation)
_COMPILED_LOCK = threading.Lock()


def forget_compiled_scenes():
  """Drops the compiled scenes `build_physics` keeps: the next build of each compiles it
  again (a first load, as a new process makes it)."""
  with _COMPILED_LOCK:
    _COMPILED.clear()


def _scene_key(composers):
  """Returns `composers` as a key of the compiled scenes, or None where one is not a
  hashable `composers.Composer` value (its scene is then compiled every time)."""
  if not all(isinstance(composer, composers_lib.Composer) for composer in composers):
    return None
  try:
    hash(composers)
  except TypeError:
    return None
  return composers


def _compile(composers):
  """Returns (the compiled model, its `variation.Variation`) of the base scene changed by
  `composers`."""
  try:
    root = composers_lib.compose(model.load_scene(), composers)
    mj_model = wrapper.MjModel.from_xml_string(root.to_xml_string(), assets=root.get_assets())
  except errors.Cx4Error:
    raise
  except ValueError as error:
    message = ' '.join(str(error).split())
    raise errors.InvalidParameterError(
        f'the scene does not compile ({message}); its composers:'
        f' {", ".join(map(repr, composers)) or "none"}') from None
  return mj_model, variation_lib.Variation(composers, root)
