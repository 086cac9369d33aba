<!--
  Vibrating flip-flow screen (VFFS): the two-frame model of Section III, eq. (9)-(10).

  x runs along the screen surface (the paper's x axis); both frames move along x only.
    main       slide joint of the main frame on the isolation springs: q = x1
    shear      slide joint of the floating frame relative to the main frame, axis -x, so that
               q = x1 - x3 = x2 (eq. 5), the paper's relative displacement
    panel1..8  spatial tendons between neighbouring beams of the two frames; slack up to
               springlength[1], a linear spring of the panel stiffness beyond it (eq. 10)
    exciter    motor on the main joint: force = gear * ctrl = (m0 r) * (w^2 sin(w t))

  Numbers are Table 2 of the paper (SI units); vffs_mj/mj/model.py applies other parameters
  through mujoco.MjSpec. See README.md beside this file.
-->
<mujoco model="vffs_screen">
  <compiler angle="radian" autolimits="true"/>

  <!-- RK4; the sweeps set the step to 1/48 of the excitation period or less (README, convergence study). -->
  <option timestep="0.0005" integrator="RK4">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="vffs">
      <geom contype="0" conaffinity="0" group="2"/>
      <site group="3" size="0.012" rgba="1 0.8 0.2 1"/>
      <default class="frame">
        <geom type="box" material="steel"/>
      </default>
      <default class="floating_frame">
        <geom type="box" material="steel_light"/>
      </default>
      <default class="beam">
        <geom type="cylinder" size="0.03" material="beam"/>
      </default>
      <default class="isolation_spring">
        <!-- k1x = 630000 N/m, c1x = 9866 N s/m (Table 2) -->
        <joint type="slide" axis="1 0 0" stiffness="630000" damping="9866" armature="0"/>
        <geom type="cylinder" size="0.06 0.12" material="rubber"/>
      </default>
      <default class="shear_spring">
        <!-- k2x = 2.7e6 N/m, c2x = 2605 N s/m (Table 2); axis -x makes q = x1 - x3 = x2 -->
        <joint type="slide" axis="-1 0 0" stiffness="2.7e6" damping="2605" armature="0"/>
        <geom type="box" size="0.05 0.03 0.05" material="rubber"/>
      </default>
      <default class="panel">
        <!-- one panel: 121,000 N/m (Section II.C.3); dead band [0, L0 + e] with L0 = 0.3375 m,
             e = 6 mm: pulls only when stretched more than e beyond the beam pitch (eq. 10) -->
        <tendon stiffness="121000" damping="0" springlength="0 0.3435" width="0.012"
                material="polyurethane"/>
      </default>
      <default class="exciter">
        <geom type="cylinder" size="0.12 0.5" material="exciter"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="steel" rgba="0.35 0.40 0.48 1"/>
    <material name="steel_light" rgba="0.62 0.66 0.72 1"/>
    <material name="beam" rgba="0.20 0.22 0.25 1"/>
    <material name="rubber" rgba="0.10 0.10 0.10 1"/>
    <material name="polyurethane" rgba="0.95 0.55 0.10 1"/>
    <material name="exciter" rgba="0.70 0.15 0.12 1"/>
  </asset>

  <worldbody>
    <!-- the rack: four posts under the isolation springs -->
    <geom name="rack_post_rl" class="frame" pos="-1.2 -0.5 0.25" size="0.05 0.05 0.25"/>
    <geom name="rack_post_rr" class="frame" pos="-1.2 0.5 0.25" size="0.05 0.05 0.25"/>
    <geom name="rack_post_fl" class="frame" pos="1.2 -0.5 0.25" size="0.05 0.05 0.25"/>
    <geom name="rack_post_fr" class="frame" pos="1.2 0.5 0.25" size="0.05 0.05 0.25"/>

    <!-- main frame carries m1 + m3/2 = 916 + 19.5 = 935.5 kg (eq. 9); the screen is
         2700 mm long and 800 mm wide (Section III.B) -->
    <body name="main_frame" pos="0 0 0.8" childclass="vffs">
      <joint name="main" class="isolation_spring"/>
      <inertial pos="0 0 0" mass="935.5" diaginertia="80 600 650"/>
      <geom name="main_side_left" class="frame" pos="0 -0.46 0" size="1.45 0.015 0.18"/>
      <geom name="main_side_right" class="frame" pos="0 0.46 0" size="1.45 0.015 0.18"/>
      <geom name="isolation_spring_rl" class="isolation_spring" pos="-1.2 -0.5 -0.33"/>
      <geom name="isolation_spring_rr" class="isolation_spring" pos="-1.2 0.5 -0.33"/>
      <geom name="isolation_spring_fl" class="isolation_spring" pos="1.2 -0.5 -0.33"/>
      <geom name="isolation_spring_fr" class="isolation_spring" pos="1.2 0.5 -0.33"/>
      <geom name="exciter" class="exciter" pos="0 0 0.45" euler="1.5708 0 0"/>
      <geom name="exciter_support_left" class="frame" pos="0 -0.46 0.3" size="0.06 0.015 0.15"/>
      <geom name="exciter_support_right" class="frame" pos="0 0.46 0.3" size="0.06 0.015 0.15"/>
      <site name="exciter" pos="0 0 0.45"/>
      <!-- beams of the main frame at x = -1.35 + 0.3375 i, i even (pitch 2.7 m / 8 panels);
           anchor sites on the line y = 0, z = 0.03 so that each panel's length is exactly
           0.3375 m +- x2 (eq. 10 holds without geometric nonlinearity) -->
      <geom name="beam0" class="beam" fromto="-1.35 -0.445 0 -1.35 0.445 0"/>
      <geom name="beam2" class="beam" fromto="-0.675 -0.445 0 -0.675 0.445 0"/>
      <geom name="beam4" class="beam" fromto="0 -0.445 0 0 0.445 0"/>
      <geom name="beam6" class="beam" fromto="0.675 -0.445 0 0.675 0.445 0"/>
      <geom name="beam8" class="beam" fromto="1.35 -0.445 0 1.35 0.445 0"/>
      <site name="anchor0" pos="-1.35 0 0.03"/>
      <site name="anchor2" pos="-0.675 0 0.03"/>
      <site name="anchor4" pos="0 0 0.03"/>
      <site name="anchor6" pos="0.675 0 0.03"/>
      <site name="anchor8" pos="1.35 0 0.03"/>

      <!-- floating frame: m2 + m3/2 = 310 + 19.5 = 329.5 kg (eq. 9) -->
      <body name="floating_frame" pos="0 0 0">
        <joint name="shear" class="shear_spring"/>
        <inertial pos="0 0 0" mass="329.5" diaginertia="20 200 210"/>
        <geom name="floating_side_left" class="floating_frame" pos="0 -0.41 0.1" size="1.2 0.01 0.06"/>
        <geom name="floating_side_right" class="floating_frame" pos="0 0.41 0.1" size="1.2 0.01 0.06"/>
        <geom name="shear_spring_rl" class="shear_spring" pos="-1.0 -0.435 0.1"/>
        <geom name="shear_spring_rr" class="shear_spring" pos="-1.0 0.435 0.1"/>
        <geom name="shear_spring_fl" class="shear_spring" pos="1.0 -0.435 0.1"/>
        <geom name="shear_spring_fr" class="shear_spring" pos="1.0 0.435 0.1"/>
        <!-- beams of the floating frame at x = -1.35 + 0.3375 i, i odd -->
        <geom name="beam1" class="beam" fromto="-1.0125 -0.4 0 -1.0125 0.4 0" material="steel_light"/>
        <geom name="beam3" class="beam" fromto="-0.3375 -0.4 0 -0.3375 0.4 0" material="steel_light"/>
        <geom name="beam5" class="beam" fromto="0.3375 -0.4 0 0.3375 0.4 0" material="steel_light"/>
        <geom name="beam7" class="beam" fromto="1.0125 -0.4 0 1.0125 0.4 0" material="steel_light"/>
        <site name="anchor1" pos="-1.0125 0 0.03"/>
        <site name="anchor3" pos="-0.3375 0 0.03"/>
        <site name="anchor5" pos="0.3375 0 0.03"/>
        <site name="anchor7" pos="1.0125 0 0.03"/>
      </body>
    </body>
  </worldbody>

  <!-- panel i spans beam i-1 to beam i: odd panels run main -> floating (they stretch when
       x2 < -e), even panels run floating -> main (they stretch when x2 > e); four pull at a
       time, so k3 = 4 x 121,000 = 484,000 N/m (Section IV.A.3) -->
  <tendon>
    <spatial name="panel1" class="panel"><site site="anchor0"/><site site="anchor1"/></spatial>
    <spatial name="panel2" class="panel"><site site="anchor1"/><site site="anchor2"/></spatial>
    <spatial name="panel3" class="panel"><site site="anchor2"/><site site="anchor3"/></spatial>
    <spatial name="panel4" class="panel"><site site="anchor3"/><site site="anchor4"/></spatial>
    <spatial name="panel5" class="panel"><site site="anchor4"/><site site="anchor5"/></spatial>
    <spatial name="panel6" class="panel"><site site="anchor5"/><site site="anchor6"/></spatial>
    <spatial name="panel7" class="panel"><site site="anchor6"/><site site="anchor7"/></spatial>
    <spatial name="panel8" class="panel"><site site="anchor7"/><site site="anchor8"/></spatial>
  </tendon>

  <!-- m0 r = 48.78 x 0.08545 = 4.168251 kg m; ctrl is w^2 sin(w t) [1/s^2] -->
  <actuator>
    <motor name="exciter" joint="main" gear="4.168251" ctrllimited="false"/>
  </actuator>

  <sensor>
    <jointpos name="x1" joint="main"/>
    <jointpos name="x2" joint="shear"/>
    <actuatorfrc name="exciter_force" actuator="exciter"/>
  </sensor>

  <keyframe>
    <key name="rest" qpos="0 0"/>
  </keyframe>
</mujoco>
