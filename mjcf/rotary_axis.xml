<!-- Reference rotary axis: direct-drive servo motor with a load disc.
     Units SI (rad, kg m^2, N m).  Parameter values mirror testbed/parameters.py
     (ROTARY_AXIS); testbed.plant writes overrides via MjSpec before compiling. -->
<mujoco model="rotary_axis">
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
    <material name="housing" rgba=".2 .2 .22 1"/>
    <material name="steel" rgba=".62 .64 .68 1"/>
    <material name="disc" rgba=".1 .45 .85 1"/>
    <material name="mark" rgba=".95 .85 .1 1"/>
  </asset>
  <worldbody>
    <light pos="0 -0.6 1" dir="0 0.5 -1"/>
    <geom name="floor" type="plane" size="0.5 0.5 .05" pos="0 0 -0.1" material="floor"/>
    <geom name="stand" type="box" size="0.05 0.05 0.02" pos="0 0 -0.08" material="housing"/>
    <geom name="motor_housing" type="cylinder" size="0.045 0.04" pos="0 0 -0.02" material="housing"/>
    <geom name="flange" type="cylinder" size="0.05 0.004" pos="0 0 0.02" material="steel"/>
    <body name="rotor" pos="0 0 0.03">
      <!-- the rotating inertia about the hinge (kg m^2) is the z entry -->
      <inertial pos="0 0 0" mass="0.5" diaginertia="2.5e-4 2.5e-4 5e-4"/>
      <joint name="hinge" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <geom name="shaft" type="cylinder" size="0.008 0.012" pos="0 0 0" material="steel" mass="0"/>
      <geom name="load_disc" type="cylinder" size="0.045 0.005" pos="0 0 0.015" material="disc" mass="0"/>
      <geom name="marker" type="box" size="0.02 0.004 0.002" pos="0.025 0 0.021" material="mark" mass="0"/>
    </body>
  </worldbody>
  <actuator>
    <!-- ctrl is the motor current (A); gear is the torque constant (N m/A) -->
    <motor name="motor" joint="hinge" gear="0.1" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
  <sensor>
    <jointpos name="position" joint="hinge"/>
    <jointvel name="velocity" joint="hinge"/>
  </sensor>
</mujoco>
