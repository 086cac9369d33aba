<!-- The planar screen of planar_rotor.xml with a floor, a light and a camera, for MuJoCo's viewer. -->
<mujoco model="vffs_planar_scene">
  <include file="planar_rotor.xml"/>
  <statistic center="0 0 1.1" extent="2.2"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="90" elevation="-10"/>
  </visual>
  <worldbody>
    <light pos="0 -3 4" dir="0 0.6 -0.8" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" rgba="0.2 0.3 0.4 1" contype="0" conaffinity="0"/>
    <camera name="side" pos="0 -5.5 1.3" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>
