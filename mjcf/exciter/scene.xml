<!-- The exciter rotor of rotor.xml on a fixed stand, with a floor, lights and a camera, for
     MuJoCo's viewer (set the motor's control, the converter frequency in rad/s, to spin it). -->
<mujoco model="vffs_exciter_rotor_scene">
  <include file="rotor.xml"/>

  <statistic center="0 0 0" extent="0.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="140" elevation="-35"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" pos="0 0 -0.3"
          contype="0" conaffinity="0"/>
    <geom name="stand" type="cylinder" size="0.05 0.1" pos="0 0 -0.2" rgba="0.35 0.40 0.48 1"
          contype="0" conaffinity="0"/>
    <camera name="overview" pos="0.9 -0.9 0.7" xyaxes="0.71 0.71 0 -0.4 0.4 0.82"/>
  </worldbody>
</mujoco>
