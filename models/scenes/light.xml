<!-- Flat ground with a light source the training loop moves between waypoints
     (brightness 3 / (0.5 + d)^2 is computed from its position). The lamp is a mocap body,
     seen but never touched. -->
<mujoco model="light">
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" friction="0.9" rgba="0.7 0.7 0.7 1"/>
    <body name="lamp" mocap="true" pos="3.5 0.5 0.05">
      <geom name="lamp" type="sphere" size="0.05" contype="0" conaffinity="0" rgba="1 0.9 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
