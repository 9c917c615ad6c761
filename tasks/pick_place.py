"""`pick_place`: the chapter's complete pick-and-place (21.5) as a dm_control task.

Scripted (the default), `before_step` runs the fourteen-state machine and the
action spec is empty. With `controller='agent'` the action is six joint targets
and one finger opening, and the weld grasp closes when the closed gripper holds
the object between its fingers and opens when the gripper opens.
"""

import collections

import numpy as np
from dm_control.rl import control
from dm_env import specs

from cx4_suite import composers
from cx4_suite import feasibility
from cx4_suite import fsm
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import validation
from cx4_suite.tasks import base
from cx4_suite.tasks import common

TIME_LIMIT = 30.0  # s
SETTLE_TIME = 3.0  # s after DONE before success is judged (the chapter's 150 steps)
REWARD_MARGIN = 0.3  # m beyond SUCCESS_DISTANCE over which the reward falls off
AGENT_CLOSED_FRACTION = 0.2  # opening below this fraction of the travel counts as closed
AGENT_OPEN_FRACTION = 0.5  # opening above this fraction of the travel releases the weld
CONTROLLERS = ('scripted', 'agent')

# A friction grasp needs 2 mm more than the fully closed gap (so each finger can
# press 1 mm into the object's side, 1 N per finger at the default finger kp) and
# 2 mm less than the open gap (about ten times the lateral tracking error at the
# grasp, so the pads pass around the object).
GRASP_MARGIN = 0.002  # m
FRICTION_CONTACTS = dict(torsional_friction=0.02, condim=4)  # pads hold against twisting
FRICTION_SOLVER = dict(cone='elliptic', impratio=10.0)  # stiff friction, no creep

# Randomised scenes: object and goal anywhere in this ring sector around the base
# axis (inside the documented top-down workspace, model.WORKSPACE_*, with room for
# the approach and carry heights), at least MIN_SEPARATION apart; yaw uniform.
SCENE_RADIUS = (0.31, 0.36)  # m
SCENE_ANGLE = 0.8  # rad either side of -X
SCENE_YAW = np.pi / 4  # rad either side of 0
MIN_SEPARATION = 0.15  # m between the object's start and the goal


def pick_place(object_half=0.0075, object_xy=(0.18, 0.30), goal=(0.18, 0.0, 0.0),
               finger_travel=0.012, kp=3200.0, v_max=0.07, a_max=0.9,
               approach_height=0.055, grasp_height=0.015, lift_height=0.12,
               carry_height=0.12, dwell=0.5, grip_time=0.6, grasp='weld',
               finger_kp=200.0, friction=1.0, controller='scripted', randomize=False,
               settle_time=SETTLE_TIME, time_limit=TIME_LIMIT, random=None,
               environment_kwargs=None):
  """Returns the chapter's pick-and-place: a 1.5 cm cube carried 0.30 m with a weld grasp.

  Args:
    object_half: the cube's half-size (m).
    object_xy: the cube's start on the floor (m).
    goal: the goal position (m).
    finger_travel: travel of each finger (m), also the opening used to approach.
    kp: position gain of the six arm servos (N m/rad).
    v_max, a_max: cruise speed (m/s) and acceleration (m/s^2) of every motion.
    approach_height, grasp_height, lift_height, carry_height: the state machine's
      heights (m), see `fsm.PickPlaceParams`.
    dwell: length of each dwell (s). grip_time: to close or open the gripper (s).
    grasp: 'weld' (the chapter's) or 'friction' (no weld: the fingers squeeze the
      object, which must then be wider than the closed gap and narrower than the
      open one by GRASP_MARGIN).
    finger_kp: position gain of the finger servos (N/m).
    friction: sliding friction of the finger pads and the object.
    controller: 'scripted' (the state machine drives the arm) or 'agent'.
    randomize: sample the object's start (and yaw) and the goal every episode
      from the ring sector SCENE_RADIUS x SCENE_ANGLE, with `random`; they then
      replace `object_xy` and `goal`.
    settle_time: time after DONE before the episode ends and success is judged (s).
    time_limit: episode length limit (s).
    random: seed or `numpy.random.RandomState`.
    environment_kwargs: passed to `control.Environment`.

  Raises:
    InvalidParameterError: a value out of its range.
    InfeasibleGraspError: a friction grasp the gripper cannot make.
    UnreachableTargetError: an object or goal the arm cannot reach top-down.
  """
  validation.choice('controller', controller, CONTROLLERS)
  validation.choice('randomize', randomize, (False, True))
  scene = [composers.resize_object(object_half), composers.place_object(object_xy),
           composers.place_goal(goal), composers.limit_finger_travel(finger_travel),
           composers.set_arm_kp(kp), composers.set_finger_kp(finger_kp)]
  if validation.choice('grasp', grasp, fsm.GRASPS) == 'friction':
    scene += [composers.set_grasp_contacts(friction, **FRICTION_CONTACTS),
              composers.set_contact_solver(**FRICTION_SOLVER)]
  else:
    scene.append(composers.set_grasp_contacts(friction, torsional_friction=0.005, condim=3))
  physics = physics_lib.build_physics(scene)
  if grasp == 'friction':
    feasibility.require_friction_grasp(physics, finger_travel, GRASP_MARGIN)
  params = fsm.PickPlaceParams(
      v_max=v_max, a_max=a_max, approach_height=approach_height,
      grasp_height=grasp_height, lift_height=lift_height, carry_height=carry_height,
      dwell=dwell, grip_time=grip_time, open_width=finger_travel, grasp=grasp)
  settle_time = validation.number_in_range('settle_time', settle_time, 0.0, 60.0, True)
  time_limit = validation.positive('time_limit', time_limit)
  task = PickPlace(params, controller=controller, randomize=randomize,
                   settle_time=settle_time, random=random)
  task.check_reachable(physics)
  return control.Environment(physics, task, control_timestep=common.CONTROL_TIMESTEP,
                             time_limit=time_limit, **(environment_kwargs or {}))


pick_place_friction = common.variant(
    pick_place, 'pick_place_friction',
    'Returns pick-and-place with a real friction grasp of a 4.6 cm cube: no weld.',
    fixed=('grasp',), grasp='friction', object_half=0.023, grasp_height=0.0,
    finger_kp=1000.0, friction=1.5)


def sample_scene(random):
  """Returns (object xy, object yaw, goal xy) drawn with `random` from the scene region."""
  def point():
    radius = random.uniform(*SCENE_RADIUS)
    angle = random.uniform(-SCENE_ANGLE, SCENE_ANGLE)
    return model.workspace_point(radius, angle, 0.0)[:2]
  object_xy = point()
  yaw = random.uniform(-SCENE_YAW, SCENE_YAW)
  goal_xy = point()
  while np.linalg.norm(goal_xy - object_xy) < MIN_SEPARATION:
    goal_xy = point()
  return object_xy, yaw, goal_xy


class PickPlace(base.Task):
  """Carry the object to the goal and set it down there."""

  def __init__(self, params, controller='scripted', randomize=False, settle_time=SETTLE_TIME,
               random=None):
    """Args: params, a `fsm.PickPlaceParams`; controller, 'scripted' or 'agent';
    randomize, whether to sample the scene every episode; settle_time (s); random,
    a seed or `numpy.random.RandomState`."""
    super().__init__(random=random)
    self.params = params
    self.controller = validation.choice('controller', controller, CONTROLLERS)
    self.randomize = randomize
    self._goal = None
    self._settle_steps = int(round(settle_time / common.CONTROL_TIMESTEP))
    self._ik = None
    self._machine = None
    self._weld_data = None
    self._action_spec = None
    self._settled = 0

  @property
  def scripted(self):
    return self.controller == 'scripted'

  @property
  def state(self):
    """The state machine's state ('APPROACH' before the first episode), or 'AGENT'."""
    if not self.scripted:
      return 'AGENT'
    return self._machine.state if self._machine else fsm.APPROACH

  @property
  def commanded_position(self):
    """The tool-point position (m) last commanded by the state machine (None for agents)."""
    return self._machine.commanded_position if self.scripted else None

  @property
  def machine(self):
    """The `fsm.PickPlaceMachine` of a scripted task (None until the first episode)."""
    return self._machine

  def check_reachable(self, physics):
    """Raises `UnreachableTargetError` unless every waypoint of the scene is reachable."""
    self._set_up(physics)
    ik.check_reachable(self._ik, model.START_POSE, fsm.waypoints(self.params, physics),
                       self.params.tool_axis)

  def _set_up(self, physics):
    """Builds the IK solver and the machine; keeps the model's pristine weld and goal."""
    if self._ik is None:
      self._ik = ik.arm_solver(physics)
      self._machine = fsm.PickPlaceMachine(self.params, self._ik)
      self._weld_data = physics.model.eq_data[model.WELD_ID].copy()
      self._goal = physics.goal_position()

  def initialize_episode(self, physics):
    self._set_up(physics)
    physics.model.eq_data[model.WELD_ID] = self._weld_data
    physics.release_weld()
    physics.set_goal_position(self._goal)
    if self.randomize:
      object_xy, yaw, goal_xy = sample_scene(self.random)
      physics.set_object_pose([*object_xy, physics.object_half_size()], yaw)
      physics.set_goal_position([*goal_xy, self._goal[2]])
    common.start_arm(physics, model.START_POSE, self.params.open_width)
    physics.forward()
    self.check_reachable(physics)
    self._machine.reset(physics)
    super().initialize_episode(physics)
    self._settled = 0  # after the base class, whose colour update runs `after_step` once

  def action_spec(self, physics):
    if self.scripted:
      return specs.BoundedArray((0,), float, np.zeros(0), np.zeros(0), name='none')
    if self._action_spec is None:  # built once: an agent's every step is checked against it
      ranges = np.vstack([physics.model.actuator_ctrlrange[physics.arm_actuator_ids],
                          physics.model.actuator_ctrlrange[physics.finger_actuator_ids[:1]]])
      names = '\t'.join(model.ARM_ACTUATORS + ('gripper_opening',))
      self._action_spec = specs.BoundedArray((7,), float, ranges[:, 0], ranges[:, 1],
                                             name=names)
    return self._action_spec

  def before_step(self, action, physics):
    if self.scripted:
      command = self._machine.step(physics)
      physics.set_arm_targets(command.arm_targets)
      physics.set_gripper_opening(command.gripper_opening)
      if command.activate_weld:
        physics.activate_weld()
      if command.release_weld:
        physics.release_weld()
    else:
      action = common.check_action(action, self.action_spec(physics))
      physics.set_arm_targets(action[:6])
      physics.set_gripper_opening(action[6])
      self._agent_weld(physics, action[6])

  def _agent_weld(self, physics, opening):
    if self.params.grasp == 'friction':
      return
    travel = self.params.open_width
    if physics.weld_active():
      if opening > AGENT_OPEN_FRACTION * travel:
        physics.release_weld()
    elif opening < AGENT_CLOSED_FRACTION * travel and physics.object_between_fingers():
      physics.activate_weld()

  def after_step(self, physics):
    if self.scripted and self._machine.done:
      self._settled += 1
    super().after_step(physics)

  def get_observation(self, physics):
    obs = collections.OrderedDict()
    obs['joint_positions'] = physics.joint_positions()
    obs['joint_velocities'] = physics.joint_velocities()
    obs['end_effector_position'] = physics.end_effector_position()
    obs['finger_opening'] = np.array([physics.finger_opening()])
    obs['object_position'] = physics.object_position()
    obs['object_orientation'] = physics.object_quaternion()
    obs['goal_position'] = physics.goal_position()
    obs['object_to_goal'] = physics.object_to_goal()
    obs['state'] = np.array([float(fsm.STATE_INDEX.get(self.state, -1))])
    obs['weld_active'] = np.array([float(physics.weld_active())])
    return obs

  def get_reward(self, physics):
    return common.gaussian_tolerance(physics.object_goal_distance(), common.SUCCESS_DISTANCE,
                                     REWARD_MARGIN)

  def get_termination(self, physics):
    if self.scripted and (self._machine.failed or (
        self._machine.done and self._settled >= self._settle_steps)):
      return 0.0
    return None

  def success(self, physics):
    """Whether the object rests within SUCCESS_DISTANCE of the goal, released."""
    placed = physics.object_goal_distance() < common.SUCCESS_DISTANCE
    if self.scripted:
      return placed and self._machine.done and self._settled >= self._settle_steps
    return placed and not physics.weld_active()

  def episode_metrics(self, physics):
    """Returns the episode's results as plain numbers and strings."""
    metrics = {
        'success': bool(self.success(physics)),
        'final_distance': physics.object_goal_distance(),
    }
    if self.scripted:
      metrics.update(
          final_state=self._machine.state,
          states=','.join(self._machine.visited),
          failure_reason=self._machine.failure_reason or '',
          ik_failures=int(self._machine.ik_failures),
          worst_ik_error_mm=1000.0 * self._machine.worst_ik_error)
    return metrics
