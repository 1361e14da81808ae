<!-- Rolling hills: a heightfield whose elevations the training loop draws from the run's
     seed (models/hills_terrain.h) after loading; the file itself is flat. 120 m x 120 m
     around a start at the origin, heights within +-0.3 m, slopes up to about 12 degrees. -->
<mujoco model="hills">
  <asset>
    <hfield name="hills" nrow="481" ncol="481" size="60 60 0.6 0.1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="hfield" hfield="hills" pos="0 0 -0.3" friction="0.9" rgba="0.55 0.65 0.45 1"/>
  </worldbody>
</mujoco>
