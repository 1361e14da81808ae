<!-- Flat ground: a plane and a light. Composes with any body. -->
<mujoco model="flat">
  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" friction="0.9" rgba="0.7 0.7 0.7 1"/>
  </worldbody>
</mujoco>
