<!-- Reference linear stage: iron-core PM linear motor on profile rails.
     Units SI.  The XML carries geometry, timestep and joint/actuator properties;
     testbed.plant adds only what MJCF cannot (LuGre/Stribeck friction, ripple,
     encoder, velocity estimate).  Parameter values mirror testbed/parameters.py
     (LINEAR_STAGE); the plant writes the overrides it is given into the model
     via MjSpec before compiling. -->
<mujoco model="linear_stage">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="1e-4" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <visual>
    <global offwidth="960" offheight="540"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".2 .3 .4" rgb2=".1 .15 .2" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="steel" rgba=".62 .64 .68 1"/>
    <material name="magnet" rgba=".25 .25 .3 1"/>
    <material name="carriage" rgba=".85 .45 .1 1"/>
    <material name="stop" rgba=".8 .1 .1 1"/>
  </asset>
  <worldbody>
    <light pos="0 -1 2" dir="0 0.4 -1"/>
    <geom name="floor" type="plane" size="1.5 1 .05" pos="0 0 -0.06" material="floor"/>
    <!-- machine base, two profile rails and the magnet track between them -->
    <geom name="base" type="box" size="0.62 0.1 0.02" pos="0 0 -0.04" material="steel"/>
    <geom name="rail_left" type="box" size="0.6 0.01 0.01" pos="0 0.06 -0.01" material="steel"/>
    <geom name="rail_right" type="box" size="0.6 0.01 0.01" pos="0 -0.06 -0.01" material="steel"/>
    <geom name="magnet_track" type="box" size="0.6 0.03 0.004" pos="0 0 -0.016" material="magnet"/>
    <geom name="stop_neg" type="box" size="0.01 0.09 0.03" pos="-0.6 0 0.0" material="stop"/>
    <geom name="stop_pos" type="box" size="0.01 0.09 0.03" pos="0.6 0 0.0" material="stop"/>
    <body name="carriage" pos="0 0 0.02">
      <!-- the moving mass (kg); geoms are visual only -->
      <inertial pos="0 0 0" mass="2.5" diaginertia="0.005 0.005 0.005"/>
      <joint name="slide" type="slide" axis="1 0 0" range="-0.5 0.5" limited="true"
             damping="0" armature="0"/>
      <geom name="table" type="box" size="0.08 0.085 0.01" pos="0 0 0.01" material="carriage" mass="0"/>
      <geom name="block_left" type="box" size="0.03 0.015 0.012" pos="0 0.06 -0.01" material="steel" mass="0"/>
      <geom name="block_right" type="box" size="0.03 0.015 0.012" pos="0 -0.06 -0.01" material="steel" mass="0"/>
      <geom name="forcer" type="box" size="0.06 0.028 0.008" pos="0 0 -0.01" material="magnet" mass="0"/>
    </body>
  </worldbody>
  <actuator>
    <!-- ctrl is the motor current (A); gear is the force constant (N/A);
         ctrlrange is the current limit -->
    <motor name="motor" joint="slide" gear="12" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
  <sensor>
    <jointpos name="position" joint="slide"/>
    <jointvel name="velocity" joint="slide"/>
  </sensor>
</mujoco>
