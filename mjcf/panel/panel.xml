<!--
  One flip-flow screen panel (Section II, Table 1) as a planar chain of rigid links.

  x runs along the span from the fixed beam to the moving beam, y across the 800 mm width,
  z up. The panel is cut into N = 16 links of l = 328 / 16 = 20.5 mm here; Python's default is
  24, rebuilt from this file through MjSpec (the convergence study in README.md):
    link_i       box of l x 800 x 4 mm; the mass of the perforated polyurethane
    stretch_i    slide joint along the chain: the elongation of element i (axial spring)
    bend_i       hinge about y at node i: the bending spring of the plate
    bend_0/N     the clamps: hinges at the two beams with the stiffness of a half element
    panel_tip    node N, welded to beam_moving (equality moving_clamp): the second clamp
    beam_moving  the moving beam on slide joint "drive": prescribed x2 = A2 sin(w t - alpha2)
                 by vffs_mj/panel/model.py at every step (qpos, qvel and a feed-forward force)
    clamp_fixed  jointless body at the fixed beam; its site fixed_end carries the force sensor:
                 the force between the fixed beam and the panel

  Material: Shore A 89, E = 17.22 MPa (eq. 3), homogenised over the 3 x 20 mm slots with the
  efficiency eta = 0.6519 of a plane-stress finite-element cell (vffs_mj/panel/homogenise.py)
  and open area phi = 0.2885 (README.md, "Apertures").
  Numbers below are those defaults at slack e = 0; vffs_mj/panel/model.py recomputes every one of
  them from its parameters through mujoco.MjSpec.
-->
<mujoco model="vffs_panel">
  <compiler angle="radian" autolimits="true"/>

  <!-- explicit joint springs: the stiffest mode is the axial one of a link pair,
       w = 2 sqrt(k_s / m_link) = 2 sqrt(1.752e6 / 0.056) = 1.12e4 rad/s, so semi-implicit Euler
       needs dt < 2 / w = 0.17 ms; 0.05 ms samples 2000 Hz every 10 steps (README.md) -->
  <option timestep="0.00005" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="vffs_panel">
      <geom contype="0" conaffinity="0" group="2"/>
      <site group="3" size="0.004" rgba="1 0.8 0.2 1"/>
      <default class="panel">
        <!-- density of the perforated sheet rho (1 - phi) = 1200 x (1 - 0.2885) = 853.8 kg/m^3;
             box centred on the element: half sizes l/2, b/2, t/2 = 10.25, 400, 2 mm -->
        <geom type="box" size="0.01025 0.4 0.002" pos="0.01025 0 0" density="853.8"
              material="polyurethane"/>
      </default>
      <default class="tip">
        <!-- node N: the weld holds it on the moving beam, so its mass moves with the prescribed
             beam and its inertia never reaches the fixed end; 0.05 kg (not less: with
             k_s / m = 1.752e6 / 0.05 the node's own mode, 5.9e3 rad/s, stays below 2 / dt) -->
        <geom type="sphere" size="0.004" mass="0.05" material="polyurethane"/>
      </default>
      <default class="stretch">
        <!-- k_s = eta E b t / l = 0.6519 x 17.219e6 x 0.8 x 0.004 / 0.0205 = 1.752e6 N/m;
             the 16 in series give eta E b t / L0 = 109,512 N/m; Kelvin-Voigt damping
             beta k_s with beta = eta_loss / (2 pi f_ref) = 0.1 / (2 pi 12 Hz) = 1.3263e-3 s:
             2324 N s/m (panels.loss_factor 0.1 at panels.loss_reference_hz 12) -->
        <joint type="slide" axis="1 0 0" stiffness="1.752e6" damping="2324"/>
      </default>
      <default class="bend">
        <!-- k_b = eta E I / l, I = b t^3 / 12 = 0.8 x 0.004^3 / 12 = 4.267e-9 m^4:
             0.6519 x 17.219e6 x 4.267e-9 / 0.0205 = 2.336 N m/rad; damping beta k_b -->
        <joint type="hinge" axis="0 1 0" stiffness="2.336" damping="3.099e-3"/>
      </default>
      <default class="clamp_hinge">
        <!-- at a clamp the curvature acts over half an element: 2 eta E I / l = 4.673 N m/rad -->
        <joint type="hinge" axis="0 1 0" stiffness="4.673" damping="6.197e-3"/>
      </default>
      <default class="drive">
        <!-- the moving beam's heavy mass makes the panel's reaction (<= 2 kN) change its
             acceleration by less than 2e3 / 1e4 = 0.2 m/s^2 within one step; the prescribed
             state is restored at every step -->
        <joint type="slide" axis="1 0 0" stiffness="0" damping="0" armature="0"/>
        <geom type="box" size="0.02 0.42 0.02" mass="10000" material="steel"/>
      </default>
      <default class="beam">
        <geom type="box" size="0.02 0.42 0.02" material="steel"/>
      </default>
      <default class="end_site">
        <site type="sphere"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="steel" rgba="0.35 0.40 0.48 1"/>
    <material name="polyurethane" rgba="0.95 0.55 0.10 1"/>
  </asset>

  <worldbody>
    <!-- the fixed beam; the panel's clamp line is its origin -->
    <body name="beam_fixed" pos="0 0 0.5" childclass="vffs_panel">
      <geom name="beam_fixed" class="beam" pos="-0.02 0 0"/>
      <!-- the clamp at the fixed beam: a jointless body, so that the force sensor at its site
           reads the whole force the fixed beam exerts on the panel, in world axes -->
      <body name="clamp_fixed">
        <site name="fixed_end" class="end_site"/>
        <body name="link_1" pos="0 0 0">
          <joint name="bend_0" class="clamp_hinge"/>
          <geom name="link_1" class="panel"/>
          <body name="link_2" pos="0.0205 0 0">
            <joint name="stretch_1" class="stretch"/>
            <joint name="bend_1" class="bend"/>
            <geom name="link_2" class="panel"/>
            <body name="link_3" pos="0.0205 0 0">
              <joint name="stretch_2" class="stretch"/>
              <joint name="bend_2" class="bend"/>
              <geom name="link_3" class="panel"/>
              <body name="link_4" pos="0.0205 0 0">
                <joint name="stretch_3" class="stretch"/>
                <joint name="bend_3" class="bend"/>
                <geom name="link_4" class="panel"/>
                <body name="link_5" pos="0.0205 0 0">
                  <joint name="stretch_4" class="stretch"/>
                  <joint name="bend_4" class="bend"/>
                  <geom name="link_5" class="panel"/>
                  <body name="link_6" pos="0.0205 0 0">
                    <joint name="stretch_5" class="stretch"/>
                    <joint name="bend_5" class="bend"/>
                    <geom name="link_6" class="panel"/>
                    <body name="link_7" pos="0.0205 0 0">
                      <joint name="stretch_6" class="stretch"/>
                      <joint name="bend_6" class="bend"/>
                      <geom name="link_7" class="panel"/>
                      <body name="link_8" pos="0.0205 0 0">
                        <joint name="stretch_7" class="stretch"/>
                        <joint name="bend_7" class="bend"/>
                        <geom name="link_8" class="panel"/>
                        <body name="link_9" pos="0.0205 0 0">
                          <joint name="stretch_8" class="stretch"/>
                          <joint name="bend_8" class="bend"/>
                          <geom name="link_9" class="panel"/>
                          <body name="link_10" pos="0.0205 0 0">
                            <joint name="stretch_9" class="stretch"/>
                            <joint name="bend_9" class="bend"/>
                            <geom name="link_10" class="panel"/>
                            <body name="link_11" pos="0.0205 0 0">
                              <joint name="stretch_10" class="stretch"/>
                              <joint name="bend_10" class="bend"/>
                              <geom name="link_11" class="panel"/>
                              <body name="link_12" pos="0.0205 0 0">
                                <joint name="stretch_11" class="stretch"/>
                                <joint name="bend_11" class="bend"/>
                                <geom name="link_12" class="panel"/>
                                <body name="link_13" pos="0.0205 0 0">
                                  <joint name="stretch_12" class="stretch"/>
                                  <joint name="bend_12" class="bend"/>
                                  <geom name="link_13" class="panel"/>
                                  <body name="link_14" pos="0.0205 0 0">
                                    <joint name="stretch_13" class="stretch"/>
                                    <joint name="bend_13" class="bend"/>
                                    <geom name="link_14" class="panel"/>
                                    <body name="link_15" pos="0.0205 0 0">
                                      <joint name="stretch_14" class="stretch"/>
                                      <joint name="bend_14" class="bend"/>
                                      <geom name="link_15" class="panel"/>
                                      <body name="link_16" pos="0.0205 0 0">
                                        <joint name="stretch_15" class="stretch"/>
                                        <joint name="bend_15" class="bend"/>
                                        <geom name="link_16" class="panel"/>
                                        <body name="panel_tip" pos="0.0205 0 0">
                                          <joint name="stretch_16" class="stretch"/>
                                          <joint name="bend_16" class="clamp_hinge"/>
                                          <geom name="panel_tip" class="tip"/>
                                          <site name="moving_end" class="end_site"/>
                                        </body>
                                      </body>
                                    </body>
                                  </body>
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- the moving beam at the beam distance D = L0 - e (here e = 0: D = 0.328 m) -->
    <body name="beam_moving" pos="0.328 0 0.5" childclass="vffs_panel">
      <joint name="drive" class="drive"/>
      <geom name="beam_moving" class="drive" pos="0.02 0 0"/>
    </body>
  </worldbody>

  <!-- the clamp at the moving beam: node N keeps the beam's position and orientation;
       hard (solimp d = 0.9999) and fast (timeconst 2 dt = 0.1 ms) -->
  <equality>
    <weld name="moving_clamp" body1="panel_tip" body2="beam_moving" relpose="0 0 0 1 0 0 0"
          solref="0.0001 1" solimp="0.9999 0.9999 0.001"/>
  </equality>

  <sensor>
    <force name="fixed_end_force" site="fixed_end"/>
    <jointpos name="x2" joint="drive"/>
  </sensor>
</mujoco>
