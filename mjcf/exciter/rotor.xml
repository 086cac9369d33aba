<!--
  The exciter of the vibrating flip-flow screen as a rotor driven by a motor of limited torque.

  The eccentric blocks are one rotor body on a hinge (joint "rotor", axis z): their mass m0 sits
  at the radius r from the shaft, so the centre of mass circles in the x-y plane with
    x = r sin(phi),   y = -r cos(phi),
  where phi is the joint angle. vffs_mj/machine/exciter.py attaches this body to the site "exciter" of
  the main frame of mjcf/screen/screen.xml (through mujoco.MjSpec), removes the screen's ideal
  force actuator and takes m0 off the main frame body, so that the moving mass stays m1 + m2 + m3.
  The frames slide along x only: the x component of the rotor's inertia force drives the main
  slide; the y component is taken by the joint constraints (as the partner of a counter-rotating
  pair would cancel it). With gravity along -z the rotor's plane is level, so gravity does no work
  on it, as in eq. (9).

  On its own (scene.xml) the rotor turns on a fixed stand. Numbers: Table 2 of the paper (m0, r)
  and the assumptions of README.md beside this file (inertia, motor); vffs_mj/machine/exciter.py applies
  other parameters through mujoco.MjSpec.
-->
<mujoco model="vffs_exciter_rotor">
  <compiler angle="radian" autolimits="true"/>

  <!-- as screen.xml; vffs_mj/machine/exciter.py sets the step of a run (64 steps a revolution or more) -->
  <option timestep="0.0005" integrator="RK4">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="exciter_rotor">
      <geom contype="0" conaffinity="0" group="2"/>
      <site group="3" size="0.012" rgba="1 0.8 0.2 1"/>
      <default class="rotor_shaft">
        <!-- bearings and fan: 0.006 N m s/rad, about 60 W at 100 rad/s (README.md) -->
        <joint type="hinge" axis="0 0 1" damping="0.006" armature="0"/>
        <geom type="cylinder" size="0.04 0.09" material="rotor_shaft"/>
      </default>
      <default class="eccentric_block">
        <geom type="box" size="0.07 0.05 0.06" material="eccentric_block"/>
      </default>
      <default class="induction_motor">
        <!-- kv = rated torque / rated slip speed = 40 N m / (0.04 x 104.7 rad/s) = 9.55 N m s/rad;
             the converter's current limit at 1.5 x 40 = 60 N m (README.md) -->
        <velocity kv="9.55" forcelimited="true" forcerange="-60 60" ctrllimited="false"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="rotor_shaft" rgba="0.55 0.55 0.58 1"/>
    <material name="eccentric_block" rgba="0.85 0.20 0.12 1"/>
  </asset>

  <worldbody>
    <!-- the eccentric blocks: m0 = 48.78 kg at r = 0.08545 m (Table 2), m0 r = 4.168251 kg m;
         own inertia about their centre of mass (with the motor's rotor) 0.22 kg m^2, so
         0.22 + m0 r^2 = 0.22 + 0.356 = 0.576 kg m^2 about the shaft (README.md) -->
    <body name="rotor" childclass="exciter_rotor">
      <joint name="rotor" class="rotor_shaft"/>
      <inertial pos="0 -0.08545 0" mass="48.78" diaginertia="0.22 0.22 0.22"/>
      <geom name="rotor_shaft" class="rotor_shaft"/>
      <geom name="eccentric_block" class="eccentric_block" pos="0 -0.08545 0"/>
      <site name="rotor_mark" pos="0 -0.15 0.07"/>
    </body>
  </worldbody>

  <!-- an induction motor on a frequency converter: near synchronous speed its torque is
       proportional to the slip, kv (W - w), with W the converter's frequency as the rotor's
       synchronous speed (ctrl, rad/s), limited to the converter's torque -->
  <actuator>
    <velocity name="motor" class="induction_motor" joint="rotor"/>
  </actuator>

  <sensor>
    <jointvel name="rotor_speed" joint="rotor"/>
    <actuatorfrc name="motor_torque" actuator="motor"/>
  </sensor>
</mujoco>
