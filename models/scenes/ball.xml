<!-- Flat ground with a ball to reach: radius 0.1 m, 0.3 kg, placed by the training loop's
     curriculum (first stage at (1.5, 0)). Its margin and equal gap make MuJoCo report its
     distance to any geom within 0.5 m as an inactive contact (no force, the same physics), so
     the training loop reads the ball's surface gap to the robot from MuJoCo itself. -->
<mujoco model="ball">
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" friction="0.9" rgba="0.7 0.7 0.7 1"/>
    <body name="ball" pos="1.5 0 0.1">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.1" mass="0.3" margin="0.5" gap="0.5" friction="0.8 0.01 0.001" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
