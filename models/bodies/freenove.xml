<!-- Freenove FNK0050 robot dog, our own MJCF from the published dimensions
     (reference section 8). Every joint reads 0 in the stand pose of the kit's inverse
     kinematics, foot at (10, 99, +-10) mm from its hip: the leg geometry below is drawn in
     that pose, so joint angles are the brain's anatomical offsets directly:
       *_yaw   abduction about the body's x axis, + = foot outward
       *_pitch thigh about y, + = leg swings forward
       *_knee  shank about y, + = more flexion (the knee points backwards)
     The kit's first servo tilts the leg plane about x (its IK's angle a), so it is an
     abduction joint here, not a vertical-axis yaw. Composes with any scene file. -->
<mujoco model="freenove">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.005" integrator="Euler" solver="Newton" iterations="50"/>

  <default>
    <default class="freenove">
      <joint type="hinge" armature="0.005" damping="0.3" limited="true"/>
      <geom friction="0.7" rgba="0.2 0.4 0.8 1" condim="3"/>
      <!-- No force limit, as the reference MJCF: a 0.3 N m limit slew-limited the hips so
           that the Mogli gait walked backwards. -->
      <position kp="3"/>
      <default class="yaw">
        <joint range="-30 30"/>
        <position ctrlrange="-0.524 0.524"/>
      </default>
      <default class="pitch">
        <joint axis="0 -1 0" range="-70 70"/>
        <position ctrlrange="-1.222 1.222"/>
      </default>
      <default class="knee">
        <joint axis="0 -1 0" range="-75 59"/>
        <position ctrlrange="-1.309 1.030"/>
      </default>
      <default class="hip_link">
        <geom type="capsule" size="0.006" fromto="0 0 0 0 0 -0.023" mass="0.010"/>
      </default>
      <default class="thigh">
        <geom type="capsule" size="0.006" fromto="0 0 0 -0.0339 0 -0.0433" mass="0.025"/>
      </default>
      <default class="shank">
        <geom type="capsule" size="0.005" fromto="0 0 0 0.0439 0 -0.0331" mass="0.018"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.008" pos="0.0439 0 -0.0331" friction="1.0" mass="0.005" rgba="0.1 0.1 0.1 1"/>
        <site type="sphere" size="0.0095" pos="0.0439 0 -0.0331" rgba="1 0 0 0.2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Standing height: hip z 0.1037 + 5 mm hip offset - foot radius: the base frame
         rests at about 0.104 m; the free joint starts it slightly above. -->
    <body name="base" pos="0 0 0.115" childclass="freenove">
      <freejoint name="root"/>
      <geom name="base_plate" type="box" size="0.068 0.038 0.010" mass="0.180"/>
      <geom name="battery" type="box" size="0.040 0.025 0.010" pos="-0.010 0 0.020" mass="0.090" rgba="0.3 0.3 0.3 1"/>
      <geom name="raspberry_pi" type="box" size="0.043 0.028 0.006" pos="0 0 -0.016" mass="0.045" rgba="0.1 0.6 0.2 1"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <body name="head" pos="0.078 0 0.012">
        <joint name="head_pan" axis="0 0 1" range="-45 45" damping="0.05"/>
        <geom name="head" type="box" size="0.012 0.024 0.010" mass="0.025" rgba="0.8 0.8 0.8 1"/>
        <!-- HC-SR04 facing forward: a rangefinder looks along its site's z axis. -->
        <site name="ultrasonic" pos="0.013 0 0" euler="0 90 0" size="0.004"/>
      </body>

      <body name="FL_hip" pos="0.068 0.038 -0.005" euler="5.77 0 0">
        <joint name="FL_yaw" class="yaw" axis="1 0 0"/>
        <geom class="hip_link"/>
        <body name="FL_thigh" pos="0 0 -0.023">
          <joint name="FL_pitch" class="pitch"/>
          <geom class="thigh"/>
          <body name="FL_shank" pos="-0.0339 0 -0.0433">
            <joint name="FL_knee" class="knee"/>
            <geom class="shank"/>
            <geom name="FL" class="foot"/>
            <site name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.068 -0.038 -0.005" euler="-5.77 0 0">
        <joint name="FR_yaw" class="yaw" axis="-1 0 0"/>
        <geom class="hip_link"/>
        <body name="FR_thigh" pos="0 0 -0.023">
          <joint name="FR_pitch" class="pitch"/>
          <geom class="thigh"/>
          <body name="FR_shank" pos="-0.0339 0 -0.0433">
            <joint name="FR_knee" class="knee"/>
            <geom class="shank"/>
            <geom name="FR" class="foot"/>
            <site name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.068 0.038 -0.005" euler="5.77 0 0">
        <joint name="RL_yaw" class="yaw" axis="1 0 0"/>
        <geom class="hip_link"/>
        <body name="RL_thigh" pos="0 0 -0.023">
          <joint name="RL_pitch" class="pitch"/>
          <geom class="thigh"/>
          <body name="RL_shank" pos="-0.0339 0 -0.0433">
            <joint name="RL_knee" class="knee"/>
            <geom class="shank"/>
            <geom name="RL" class="foot"/>
            <site name="RL_foot" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.068 -0.038 -0.005" euler="-5.77 0 0">
        <joint name="RR_yaw" class="yaw" axis="-1 0 0"/>
        <geom class="hip_link"/>
        <body name="RR_thigh" pos="0 0 -0.023">
          <joint name="RR_pitch" class="pitch"/>
          <geom class="thigh"/>
          <body name="RR_shank" pos="-0.0339 0 -0.0433">
            <joint name="RR_knee" class="knee"/>
            <geom class="shank"/>
            <geom name="RR" class="foot"/>
            <site name="RR_foot" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FL_yaw" joint="FL_yaw" class="yaw"/>
    <position name="FL_pitch" joint="FL_pitch" class="pitch"/>
    <position name="FL_knee" joint="FL_knee" class="knee"/>
    <position name="FR_yaw" joint="FR_yaw" class="yaw"/>
    <position name="FR_pitch" joint="FR_pitch" class="pitch"/>
    <position name="FR_knee" joint="FR_knee" class="knee"/>
    <position name="RL_yaw" joint="RL_yaw" class="yaw"/>
    <position name="RL_pitch" joint="RL_pitch" class="pitch"/>
    <position name="RL_knee" joint="RL_knee" class="knee"/>
    <position name="RR_yaw" joint="RR_yaw" class="yaw"/>
    <position name="RR_pitch" joint="RR_pitch" class="pitch"/>
    <position name="RR_knee" joint="RR_knee" class="knee"/>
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
