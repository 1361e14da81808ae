// The MuJoCo binding of a body: fills Sensors from named joints and sensors (never fixed
// qpos offsets, decision 11), applies a MotorCommand, detects falls, resets, and applies
// a hardware drift profile. One control step is one 5 ms physics step.
#pragma once

#include <array>
#include <limits>

#include "core/body_conventions.h"
#include "core/random.h"
#include "models/body_description.h"
#include "models/drift_profile.h"
#include "models/world.h"

namespace flocke {

class MujocoBody {
 public:
  // Resolves every name of `description` in `world`; throws Error for a missing one.
  MujocoBody(World world, BodyDescription description);

  // The body standing at (x, y) facing `yaw`, at rest, commands at the stand pose, its
  // feet just above the highest ground under it; the rest of the world (a ball, a lamp)
  // is left as it is.
  void reset(float x = 0.0f, float y = 0.0f, float yaw_rad = 0.0f);
  void apply(const MotorCommand& command);
  // Drift forces (if any), then one physics step.
  void step();
  // The body's part of the sensors (joints, IMU, velocities, progress, range, fall).
  void read(Sensors& sensors) const;

  bool fallen() const;
  float x() const;
  float y() const;
  // The base's height above the ground under it (the world's z on flat scenes).
  float height() const;
  // World z of the ground under (x, y): a heightfield's (hills), else 0.
  float ground_z(float x, float y) const;
  // The scene's heightfield geom, or -1 on flat ground.
  int terrain_geom() const { return terrain_geom_; }
  float yaw() const;
  // R_zz: the body z axis projected on the world z axis (1 level, < 0 upside down).
  float vertical() const;
  int feet_in_contact() const;
  // The robot against one geom, as MuJoCo's contacts of the last step have it: whether a
  // contact is active (touching: a wall hit, the ball nudged) and the nearest surface gap
  // (< 0 penetrating). A geom with a margin and an equal gap (the ball) reports gaps within
  // its margin without any force; beyond it, or with no margin, nearest_gap_m is +inf.
  struct Proximity {
    bool touching = false;
    double nearest_gap_m = std::numeric_limits<double>::infinity();
  };
  Proximity proximity_to(int geom_id) const;
  bool touches(int geom_id) const { return proximity_to(geom_id).touching; }

  void set_drift(const DriftProfile& profile, std::uint64_t seed);

  World& world() { return world_; }
  const World& world() const { return world_; }
  const BodyDescription& description() const { return description_; }
  double time_s() const { return world_.data()->time; }

 private:
  float sensor(int adr) const { return static_cast<float>(world_.data()->sensordata[adr]); }
  void apply_drift();
  void apply_pd();
  float start_ground_z(float x, float y) const;

  World world_;
  BodyDescription description_;
  std::array<int, kMotorCount> qpos_adr_{}, dof_adr_{}, actuator_{};
  std::array<double, kMotorCount> target_{};  // joint targets of the last command
  int root_qpos_ = 0, root_dof_ = 0, base_body_ = 0;
  int terrain_geom_ = -1;  // the scene's heightfield geom, or -1 on flat ground
  int orientation_adr_ = 0, gyro_adr_ = 0, velocity_adr_ = 0, range_adr_ = -1;
  std::array<int, kLegCount> touch_adr_{};
  float previous_x_ = 0.0f, previous_y_ = 0.0f, progress_m_ = 0.0f;
  DriftProfile drift_;
  float roll_bias_rad_ = 0.0f;  // IMU roll offset of the drift profile, this step
  Random drift_random_{1};
};

}  // namespace flocke
