<!--
  The CX4 A601C pick-and-place scene: the arm (cx4_a601c.xml) on its pedestal, a
  floor at z = 0, lights, named cameras, the object to move, the goal, and the weld
  that the chapter's scripted grasp switches on.

  target_object (in cx4_a601c_object.xml): a free 4 cm cube (half-size 0.02 m) resting on the floor at
  (0.18, 0.30). goal_position: a world site on the floor at (0.18, 0.00), 0.30 m
  from the object. Both are reachable with the tool pointing straight down.

  The object lives in a file of its own, included after the arm, so that its free
  joint follows the arm's eight joints in qpos whether MuJoCo or dm_control.mjcf
  loads this file: dm_control merges included files after the including file's own
  bodies, so a body defined here would come first there.

  Equality constraint 0, "grasp": weld of body1 = target_object to body2 =
  gripper_mount, inactive at start. Its relpose (eq_data[3:10]) is the pose of the
  gripper in the object's frame and is written when the grasp closes.

  The self / effector / target materials and their _default / _highlight variants
  serve dm_control's visualize_reward colouring.
-->
<mujoco model="cx4_a601c_simulation">
  <include file="cx4_a601c.xml"/>
  <include file="cx4_a601c_object.xml"/>

  <option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>

  <!-- The arena holds each step's contacts and constraints: a friction grasp uses
       40 KB at most (MjData.maxuse_arena). 2 MiB leaves fifty times that, where
       MuJoCo's default sizing would give every MjData, scratch ones included, 14 MiB. -->
  <size memory="2M"/>

  <visual>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="720" azimuth="150" elevation="-25"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
  </visual>

  <statistic center="0.2 0.15 0.15" extent="0.8"/>

  <asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0" width="512" height="512"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.1 0.2 0.3" rgb2="0.2 0.3 0.4" width="300" height="300" mark="edge" markrgb="0.2 0.3 0.4"/>
    <!-- No reflectance: mirror images cost a second scene pass, 1.5x the render time on a CPU. -->
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="false" reflectance="0"/>
    <material name="self" rgba="0.7 0.5 0.3 1"/>
    <material name="self_default" rgba="0.7 0.5 0.3 1"/>
    <material name="self_highlight" rgba="0 0.5 0.3 1"/>
    <material name="effector" rgba="0.7 0.4 0.2 1"/>
    <material name="effector_default" rgba="0.7 0.4 0.2 1"/>
    <material name="effector_highlight" rgba="0 0.5 0.3 1"/>
    <material name="target" rgba="0.6 0.3 0.3 0.5"/>
    <material name="target_default" rgba="0.6 0.3 0.3 0.5"/>
    <material name="target_highlight" rgba="0.6 0.3 0.3 0.3"/>
    <material name="object" rgba="0.15 0.45 0.85 1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0.2 0.15 2.0" dir="0 0 -1" directional="true" castshadow="true" diffuse="0.6 0.6 0.6"/>
    <light name="fill" pos="-0.8 -0.6 1.2" dir="0.6 0.45 -0.65" castshadow="false" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="1.5 1.5 0.05" material="grid" condim="3"/>

    <camera name="front" pos="-0.495 0.591 0.649" xyaxes="-0.5 -0.866 0 0.407 -0.235 0.883"/>
    <camera name="side" pos="0.3 -0.801 0.509" xyaxes="1 0 0 0 0.309 0.951"/>
    <camera name="top" pos="0.3 0.15 0.95" xyaxes="1 0 0 0 1 0"/>
    <camera name="perspective" pos="-0.339 -0.371 0.623" xyaxes="0.643 -0.766 0 0.36 0.302 0.883"/>

    <site name="goal_position" pos="0.18 0.00 0" size="0.03 0.001" type="cylinder" material="target"/>

  </worldbody>

  <equality>
    <weld name="grasp" body1="target_object" body2="gripper_mount" active="false" solref="0.004 1"/>
  </equality>
</mujoco>
