<!--
  CX4 A601C: a small six-joint arm with a two-finger parallel gripper.

  Kinematics (all body frames are aligned with the world at the zero pose):
    joint_j1  yaw about +Z at the top of a 0.36 m pedestal standing at (0.48, 0.15)
    joint_j2  shoulder pitch, joint_j3 elbow pitch, joint_j5 wrist pitch: parallel
              axes along -Y, so a positive angle tips the arm down
    joint_j4  forearm roll and joint_j6 tool roll, about the tool direction (-X)
  At the zero pose the arm lies stretched along -X at the shoulder's height (0.46 m):
  0.27 m upper arm, 0.25 m forearm and 0.085 m from the wrist pitch axis to the
  tool point, 0.605 m in all. The pedestal's place keeps the scene's object and goal
  (0.335 m from the base axis) clear of the wrist singularity (joint_j5 = 0) when the
  tool points down.
  The tool axis is the end_effector site's -X axis; when joint_j2 + joint_j3 +
  joint_j5 = pi/2 (and j4 = 0) it points straight down, as in the start pose
  [0, 0.52, 0.26, 0, 0.79, 0] (the "home" keyframe).

  Gripper: the fingers slide outward along the gripper's Z axis (world Z at the zero
  pose), 0 to 0.03 m each. Finger pads are 0.012 m thick (half-thickness 0.006 m) and
  their centres sit 0.026 m from the gripper axis, so the net gap between the pads is
  0.040 m + 2 g at an opening g.

  Keyframe "home": the chapter's start pose with the fingers closed. It lists the
  arm's and the fingers' eight values only: MuJoCo fills the rest of qpos (the
  scene's free objects) from their bodies' own placement.

  Units: m, kg, s, rad. Masses and inertias are explicit and plausible for an arm of
  this size; gravity is compensated through the actuators (gravcomp with
  actuatorgravcomp), as a real arm's controller does.
-->
<mujoco model="cx4_a601c">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="cx4">
      <joint type="hinge" actuatorgravcomp="true"/>
      <position kp="800" kv="80" forcelimited="true"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" material="self"/>
      </default>
      <default class="pad">
        <geom type="box" group="2" condim="3" friction="1 0.005 0.0001" material="effector"/>
      </default>
      <default class="large_joint">
        <joint damping="0.5" armature="0.05"/>
        <position forcerange="-80 80"/>
      </default>
      <!-- armature: the reflected inertia of the wrist's geared servos. It keeps a saturated
           servo stable at the 2 ms step: a clamped force drops out of the implicit
           integrator, and kv 80 then needs kv * timestep / inertia < 2 (inertia > 0.08). -->
      <default class="small_joint">
        <joint damping="0.1" armature="0.1"/>
        <position forcerange="-20 20"/>
      </default>
      <default class="finger">
        <joint type="slide" range="0 0.03" damping="0.5" armature="0.001"/>
        <position kp="200" kv="5" ctrlrange="0 0.03" forcerange="-10 10"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" pos="0.48 0.15 0" childclass="cx4">
      <geom name="pedestal" class="visual" type="cylinder" fromto="0 0 0 0 0 0.36" size="0.07"/>
      <body name="link1" pos="0 0 0.36" gravcomp="1">
        <inertial pos="0 0 0.05" mass="2.0" diaginertia="0.004 0.004 0.003"/>
        <joint name="joint_j1" class="large_joint" axis="0 0 1" range="-2.9671 2.9671"/>
        <geom name="link1_geom" class="visual" type="cylinder" fromto="0 0 0 0 0 0.08" size="0.06"/>
        <geom name="shoulder_geom" class="visual" type="cylinder" fromto="0 0.05 0.10 0 -0.05 0.10" size="0.05"/>
        <body name="link2" pos="0 0 0.10" gravcomp="1">
          <inertial pos="-0.135 0 0" mass="1.5" diaginertia="0.0012 0.0097 0.0097"/>
          <joint name="joint_j2" class="large_joint" axis="0 -1 0" range="-1.5708 2.0944"/>
          <geom name="upper_arm_geom" class="visual" fromto="0 0 0 -0.27 0 0" size="0.04"/>
          <body name="link3" pos="-0.27 0 0" gravcomp="1">
            <inertial pos="-0.06 0 0" mass="0.9" diaginertia="0.0006 0.0015 0.0015"/>
            <joint name="joint_j3" class="large_joint" axis="0 -1 0" range="-1.0472 2.7925"/>
            <geom name="elbow_geom" class="visual" type="cylinder" fromto="0 0.045 0 0 -0.045 0" size="0.04"/>
            <geom name="forearm_geom" class="visual" fromto="0 0 0 -0.12 0 0" size="0.033"/>
            <body name="link4" pos="-0.12 0 0" gravcomp="1">
              <inertial pos="-0.065 0 0" mass="0.6" diaginertia="0.0003 0.001 0.001"/>
              <joint name="joint_j4" class="small_joint" axis="-1 0 0" range="-2.9671 2.9671"/>
              <geom name="wrist1_geom" class="visual" fromto="0 0 0 -0.13 0 0" size="0.028"/>
              <body name="link5" pos="-0.13 0 0" gravcomp="1">
                <inertial pos="-0.0125 0 0" mass="0.35" diaginertia="0.0002 0.0002 0.0002"/>
                <joint name="joint_j5" class="small_joint" axis="0 -1 0" range="-2.0944 2.0944"/>
                <geom name="wrist2_geom" class="visual" type="cylinder" fromto="0 0.03 0 0 -0.03 0" size="0.028"/>
                <body name="link6" pos="-0.025 0 0" gravcomp="1">
                  <inertial pos="-0.0075 0 0" mass="0.15" diaginertia="0.0001 0.0001 0.0001"/>
                  <joint name="joint_j6" class="small_joint" axis="-1 0 0" range="-3.1416 3.1416"/>
                  <geom name="flange_geom" class="visual" type="cylinder" fromto="0 0 0 -0.015 0 0" size="0.025"/>
                  <body name="gripper_mount" pos="-0.015 0 0" gravcomp="1">
                    <inertial pos="-0.0075 0 0" mass="0.3" diaginertia="0.0004 0.0003 0.0002"/>
                    <geom name="palm_geom" class="pad" size="0.0075 0.02 0.065" pos="-0.0075 0 0" material="self"/>
                    <site name="end_effector" pos="-0.045 0 0" size="0.004" rgba="1 0.2 0.2 0.6" group="4"/>
                    <camera name="gripper" pos="0.01 0.07 0" xyaxes="0 0 1 0.5 -1 0" fovy="75"/>
                    <body name="left_finger" pos="-0.0375 0 0.026" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.03" diaginertia="1.4e-6 5.4e-6 6.1e-6"/>
                      <joint name="joint_left_finger" class="finger" axis="0 0 1"/>
                      <geom name="left_finger_geom" class="pad" size="0.0225 0.01 0.006"/>
                    </body>
                    <body name="right_finger" pos="-0.0375 0 -0.026" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.03" diaginertia="1.4e-6 5.4e-6 6.1e-6"/>
                      <joint name="joint_right_finger" class="finger" axis="0 0 -1"/>
                      <geom name="right_finger_geom" class="pad" size="0.0225 0.01 0.006"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="pos_j1" class="large_joint" joint="joint_j1" ctrlrange="-2.9671 2.9671"/>
    <position name="pos_j2" class="large_joint" joint="joint_j2" ctrlrange="-1.5708 2.0944"/>
    <position name="pos_j3" class="large_joint" joint="joint_j3" ctrlrange="-1.0472 2.7925"/>
    <position name="pos_j4" class="small_joint" joint="joint_j4" ctrlrange="-2.9671 2.9671"/>
    <position name="pos_j5" class="small_joint" joint="joint_j5" ctrlrange="-2.0944 2.0944"/>
    <position name="pos_j6" class="small_joint" joint="joint_j6" ctrlrange="-3.1416 3.1416"/>
    <position name="pos_gripper_left" class="finger" joint="joint_left_finger"/>
    <position name="pos_gripper_right" class="finger" joint="joint_right_finger"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0.52 0.26 0 0.79 0 0 0" ctrl="0 0.52 0.26 0 0.79 0 0 0"/>
  </keyframe>
</mujoco>
