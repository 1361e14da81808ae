<!-- Unitree Go2 stand-in from primitive geometry (reference section 8, decision 12): the
     Menagerie Go2's link lengths, masses and joint layout with boxes, capsules and
     spheres, no meshes. Inertias come from the geoms. Torque motors; the binding closes
     the PD loop (kp 60/60/80, kd 2/2/3). Joint zero is the Menagerie's: the stand pose is
     the keyframe (hip 0, thigh 0.9, calf -1.8). -->
<mujoco model="go2">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" solver="Newton" iterations="50"/>

  <default>
    <default class="go2">
      <joint type="hinge" damping="0.1" armature="0.01" limited="true"/>
      <geom friction="0.6" condim="3" rgba="0.25 0.25 0.3 1"/>
      <motor ctrlrange="-23.7 23.7"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-1.0472 1.0472"/>
      </default>
      <default class="hip">
        <joint axis="0 1 0" range="-1.5708 3.4907"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2.7227 -0.83776"/>
        <motor ctrlrange="-45.43 45.43"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.022" pos="0 0 -0.213" condim="6" friction="0.8 0.02 0.01" mass="0.04" rgba="0.1 0.1 0.1 1"/>
        <site type="sphere" size="0.026" pos="0 0 -0.213" rgba="1 0 0 0.2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.30" childclass="go2">
      <freejoint name="root"/>
      <geom name="trunk" type="box" size="0.188 0.047 0.057" mass="6.921"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="ultrasonic" pos="0.19 0 0" euler="0 1.5708 0" size="0.01"/>

      <body name="FL_hip" pos="0.1934 0.0465 0">
        <joint name="FL_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.046 0.02" euler="1.5708 0 0" pos="0 0.055 0" mass="0.678"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <joint name="FL_thigh_joint" class="hip"/>
          <geom type="box" size="0.015 0.017 0.1065" pos="0 0 -0.1065" mass="1.152"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <joint name="FL_calf_joint" class="knee"/>
            <geom type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.201"/>
            <geom name="FL" class="foot"/>
            <site name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <joint name="FR_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.046 0.02" euler="1.5708 0 0" pos="0 -0.055 0" mass="0.678"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <joint name="FR_thigh_joint" class="hip"/>
          <geom type="box" size="0.015 0.017 0.1065" pos="0 0 -0.1065" mass="1.152"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <joint name="FR_calf_joint" class="knee"/>
            <geom type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.201"/>
            <geom name="FR" class="foot"/>
            <site name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <joint name="RL_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.046 0.02" euler="1.5708 0 0" pos="0 0.055 0" mass="0.678"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <joint name="RL_thigh_joint" class="hip"/>
          <geom type="box" size="0.015 0.017 0.1065" pos="0 0 -0.1065" mass="1.152"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <joint name="RL_calf_joint" class="knee"/>
            <geom type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.201"/>
            <geom name="RL" class="foot"/>
            <site name="RL_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <joint name="RR_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.046 0.02" euler="1.5708 0 0" pos="0 -0.055 0" mass="0.678"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <joint name="RR_thigh_joint" class="hip"/>
          <geom type="box" size="0.015 0.017 0.1065" pos="0 0 -0.1065" mass="1.152"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <joint name="RR_calf_joint" class="knee"/>
            <geom type="capsule" size="0.012" fromto="0 0 0 0 0 -0.19" mass="0.201"/>
            <geom name="RR" class="foot"/>
            <site name="RR_foot" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="FL_hip" joint="FL_hip_joint" class="abduction"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" class="hip"/>
    <motor name="FL_calf" joint="FL_calf_joint" class="knee"/>
    <motor name="FR_hip" joint="FR_hip_joint" class="abduction"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" class="hip"/>
    <motor name="FR_calf" joint="FR_calf_joint" class="knee"/>
    <motor name="RL_hip" joint="RL_hip_joint" class="abduction"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" class="hip"/>
    <motor name="RL_calf" joint="RL_calf_joint" class="knee"/>
    <motor name="RR_hip" joint="RR_hip_joint" class="abduction"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" class="hip"/>
    <motor name="RR_calf" joint="RR_calf_joint" class="knee"/>
  </actuator>

  <sensor>
    <accelerometer name="imu_accel" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <velocimeter name="imu_velocity" site="imu"/>
    <rangefinder name="ultrasonic" site="ultrasonic" cutoff="4"/>
    <touch name="FL_touch" site="FL_foot"/>
    <touch name="FR_touch" site="FR_foot"/>
    <touch name="RL_touch" site="RL_foot"/>
    <touch name="RR_touch" site="RR_foot"/>
  </sensor>
</mujoco>
