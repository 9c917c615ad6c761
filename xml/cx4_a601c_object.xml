<!--
  The object of the CX4 A601C pick-and-place scene: a free 4 cm cube (half-size
  0.02 m, density 500 kg/m^3, 32 g) resting on the floor at (0.18, 0.30), with
  the site object_center at its centre. Included by cx4_a601c_simulation.xml after
  the arm.
-->
<mujoco model="cx4_a601c_object">
  <worldbody>
    <body name="target_object" pos="0.18 0.30 0.02">
      <freejoint name="object_joint"/>
      <geom name="object_geom" type="box" size="0.02 0.02 0.02" density="500" condim="3" friction="1 0.005 0.0001" material="object"/>
      <site name="object_center" size="0.004" rgba="1 1 1 0.8" group="4"/>
    </body>
  </worldbody>
</mujoco>
