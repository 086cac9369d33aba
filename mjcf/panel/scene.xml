<!-- The panel of panel.xml with a floor, lights and a camera, for MuJoCo's viewer. -->
<mujoco model="vffs_panel_scene">
  <include file="panel.xml"/>

  <statistic center="0.164 0 0.45" extent="0.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0.2 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="0"
          conaffinity="0"/>
    <!-- side view along -y: the sag of the slack panel is in the picture plane -->
    <camera name="side" pos="0.164 -1.2 0.5" xyaxes="1 0 0 0 0 1"/>
    <camera name="overview" pos="0.9 -0.9 0.9" xyaxes="0.71 0.71 0 -0.4 0.4 0.82"/>
  </worldbody>
</mujoco>
