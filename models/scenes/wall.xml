<!-- Flat ground with a static wall centred 0.8 m ahead of the start (its face at 0.7 m): 3 m wide, 0.2 m thick,
     0.3 m high (reference section 6). -->
<mujoco model="wall">
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" friction="0.9" rgba="0.7 0.7 0.7 1"/>
    <geom name="wall" type="box" pos="0.8 0 0.15" size="0.1 1.5 0.15" rgba="0.6 0.3 0.2 1"/>
  </worldbody>
</mujoco>
