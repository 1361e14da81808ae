// MuJoCo body binding.
#include "models/mujoco_body.h"

#include <algorithm>
#include <cmath>

#include "models/hills_terrain.h"

namespace flocke {
namespace {

constexpr float kDegToRad = 0.017453293f;

int sensor_adr(const World& world, const std::string& name) {
  return world.model()->sensor_adr[world.id_of(mjOBJ_SENSOR, name, "sensor")];
}

}  // namespace

MujocoBody::MujocoBody(World world, BodyDescription description)
    : world_(std::move(world)), description_(std::move(description)) {
  const mjModel* m = world_.model();
  for (int j = 0; j < kMotorCount; ++j) {
    const int joint = world_.id_of(mjOBJ_JOINT, description_.joints[j], "joint");
    if (m->jnt_type[joint] != mjJNT_HINGE) {
      throw Error(ErrorKind::kInvalidArgument, world_.body_file().string() + ": joint '" +
                                                   description_.joints[j] + "' must be a hinge");
    }
    qpos_adr_[j] = m->jnt_qposadr[joint];
    dof_adr_[j] = m->jnt_dofadr[joint];
    actuator_[j] = world_.id_of(mjOBJ_ACTUATOR, description_.actuators[j], "actuator");
  }
  const int root = world_.id_of(mjOBJ_JOINT, description_.root_joint, "joint");
  if (m->jnt_type[root] != mjJNT_FREE) {
    throw Error(ErrorKind::kInvalidArgument, world_.body_file().string() + ": joint '" +
                                                 description_.root_joint +
                                                 "' must be a free joint");
  }
  root_qpos_ = m->jnt_qposadr[root];
  root_dof_ = m->jnt_dofadr[root];
  base_body_ = world_.id_of(mjOBJ_BODY, description_.base_body, "body");
  orientation_adr_ = sensor_adr(world_, description_.orientation_sensor);
  gyro_adr_ = sensor_adr(world_, description_.gyro_sensor);
  velocity_adr_ = sensor_adr(world_, description_.velocity_sensor);
  if (!description_.range_sensor.empty())
    range_adr_ = sensor_adr(world_, description_.range_sensor);
  for (int leg = 0; leg < kLegCount; ++leg)
    touch_adr_[leg] = sensor_adr(world_, description_.foot_touch_sensors[leg]);
  terrain_geom_ = find_heightfield_geom(m);
  mj_resetData(m, world_.data());
  reset();
}

// Only the robot is put back: a ball or a lamp of the scene stays where it is.
void MujocoBody::reset(float x, float y, float yaw_rad) {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  // Every joint of the robot's tree (legs, and unactuated ones such as the head that a
  // wall may have knocked aside) back to its model position, at rest.
  const int robot_root = m->body_rootid[base_body_];
  for (int joint = 0; joint < m->njnt; ++joint) {
    if (m->body_rootid[m->jnt_bodyid[joint]] != robot_root) continue;
    const int qpos_end = joint + 1 < m->njnt ? m->jnt_qposadr[joint + 1] : m->nq;
    const int dof_end = joint + 1 < m->njnt ? m->jnt_dofadr[joint + 1] : m->nv;
    for (int q = m->jnt_qposadr[joint]; q < qpos_end; ++q) d->qpos[q] = m->qpos0[q];
    for (int v = m->jnt_dofadr[joint]; v < dof_end; ++v) d->qvel[v] = 0.0;
  }
  for (int i = 0; i < m->nv; ++i) d->qacc_warmstart[i] = 0.0;
  double* root = d->qpos + root_qpos_;
  root[0] = x;
  root[1] = y;
  root[2] = start_ground_z(x, y) + description_.stand_height_m + 0.005;
  root[3] = std::cos(0.5 * yaw_rad);  // rotation about z only
  root[4] = 0.0;
  root[5] = 0.0;
  root[6] = std::sin(0.5 * yaw_rad);
  for (int j = 0; j < kMotorCount; ++j) {
    d->qpos[qpos_adr_[j]] = description_.joint_home[j];
    target_[j] = description_.joint_home[j];
    d->ctrl[actuator_[j]] =
        description_.drive == DriveKind::kPositionServo ? description_.joint_home[j] : 0.0;
  }
  mj_forward(m, d);
  previous_x_ = x;
  previous_y_ = y;
  progress_m_ = 0.0f;
}

void MujocoBody::apply(const MotorCommand& command) {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  for (int j = 0; j < kMotorCount; ++j) {
    const float u = std::isfinite(command.u[j]) ? std::clamp(command.u[j], -1.0f, 1.0f) : 0.0f;
    target_[j] = description_.joint_home[j] +
                 description_.joint_sign[j] * u * description_.units.of(j % kJointsPerLeg);
    if (description_.drive == DriveKind::kPositionServo) {
      const int a = actuator_[j];
      double target = target_[j];
      if (m->actuator_ctrllimited[a])
        target = std::clamp(target, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
      d->ctrl[a] = target;
    }
  }
}

// The PD layer of torque-driven bodies, evaluated at every physics step.
void MujocoBody::apply_pd() {
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  for (int j = 0; j < kMotorCount; ++j) {
    const int kind = j % kJointsPerLeg;
    const int a = actuator_[j];
    double torque = description_.pd_kp[kind] * (target_[j] - d->qpos[qpos_adr_[j]]) -
                    description_.pd_kd[kind] * d->qvel[dof_adr_[j]];
    if (m->actuator_ctrllimited[a])
      torque = std::clamp(torque, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
    d->ctrl[a] = torque;
  }
}

// Before each physics step: a yaw torque of k x clip(rate + N(0, sd), +-max) N m (the
// reference's k = 0.05, calibrated per body). The roll bias is what the real unit's IMU
// reports when level, so it is added to the IMU roll that read() returns (see there), not
// applied as the reference's lateral force 0.5 g sin(roll): on flat ground a tilted IMU
// pushes nothing, and that force alone turned the walking Freenove 45 degrees off its
// light.
void MujocoBody::apply_drift() {
  double* force = world_.data()->xfrc_applied + 6 * base_body_;
  if (!drift_.enabled) return;
  const float rate =
      drift_.yaw_rate_deg_per_s + drift_.yaw_noise_std_deg_per_s * drift_random_.normal();
  const float limit = drift_.yaw_max_rate_deg_per_s;
  force[5] = description_.drift_torque_per_deg_s * std::clamp(rate, -limit, limit);
  roll_bias_rad_ =
      (drift_.roll_mean_deg + drift_.roll_noise_std_deg * drift_random_.normal()) * kDegToRad;
}

void MujocoBody::step() {
  apply_drift();
  if (description_.drive == DriveKind::kTorquePd) apply_pd();
  mj_step(world_.model(), world_.data());
  const float heading = yaw();
  progress_m_ = (x() - previous_x_) * std::cos(heading) + (y() - previous_y_) * std::sin(heading);
  previous_x_ = x();
  previous_y_ = y();
}

float MujocoBody::x() const { return static_cast<float>(world_.data()->qpos[root_qpos_]); }
float MujocoBody::y() const { return static_cast<float>(world_.data()->qpos[root_qpos_ + 1]); }
float MujocoBody::height() const {
  const float z = static_cast<float>(world_.data()->qpos[root_qpos_ + 2]);
  return terrain_geom_ < 0 ? z : z - ground_z(x(), y());
}

float MujocoBody::ground_z(float x, float y) const {
  if (terrain_geom_ < 0) return 0.0f;
  return static_cast<float>(heightfield_ground_z(world_.model(), terrain_geom_, x, y));
}

// The highest ground within a stand height of (x, y), so that no foot starts inside a
// slope (the body then drops a few centimetres onto the lower feet).
float MujocoBody::start_ground_z(float x, float y) const {
  if (terrain_geom_ < 0) return 0.0f;
  const float radius = description_.stand_height_m;
  float highest = ground_z(x, y);
  for (int k = 0; k < 8; ++k) {
    const float angle = 0.7853982f * static_cast<float>(k);
    highest =
        std::max(highest, ground_z(x + radius * std::cos(angle), y + radius * std::sin(angle)));
  }
  return highest;
}

float MujocoBody::yaw() const {
  const double* q = world_.data()->qpos + root_qpos_ + 3;
  return static_cast<float>(
      std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3])));
}

float MujocoBody::vertical() const {
  return static_cast<float>(world_.data()->xmat[9 * base_body_ + 8]);
}

bool MujocoBody::fallen() const {
  return height() < description_.fall_height_m || vertical() < description_.fall_vertical;
}

MujocoBody::Proximity MujocoBody::proximity_to(int geom_id) const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  const int robot_root = m->body_rootid[base_body_];
  Proximity p;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int other = c.geom1 == geom_id ? c.geom2 : c.geom2 == geom_id ? c.geom1 : -1;
    if (other < 0 || m->body_rootid[m->geom_bodyid[other]] != robot_root) continue;
    p.nearest_gap_m = std::min(p.nearest_gap_m, c.dist);
    if (c.exclude == 0) p.touching = true;  // 1 = inside the gap: seen, no force
  }
  return p;
}

int MujocoBody::feet_in_contact() const {
  int feet = 0;
  for (int adr : touch_adr_) feet += sensor(adr) > 0.01f;
  return feet;
}

void MujocoBody::read(Sensors& s) const {
  const mjData* d = world_.data();
  for (int j = 0; j < kMotorCount; ++j) {
    const float sign = description_.joint_sign[j];
    s.joint_angle_rad[j] =
        sign * static_cast<float>(d->qpos[qpos_adr_[j]] - description_.joint_home[j]);
    s.joint_velocity_rad_s[j] = sign * static_cast<float>(d->qvel[dof_adr_[j]]);
  }
  // ZYX Euler angles of the IMU orientation; with x forward, y left, z up, roll + is the
  // right side down and pitch + the nose down (body_conventions.h).
  const float w = sensor(orientation_adr_), qx = sensor(orientation_adr_ + 1);
  const float qy = sensor(orientation_adr_ + 2), qz = sensor(orientation_adr_ + 3);
  s.roll_rad =
      std::atan2(2.0f * (w * qx + qy * qz), 1.0f - 2.0f * (qx * qx + qy * qy)) + roll_bias_rad_;
  s.pitch_rad = std::asin(std::clamp(2.0f * (w * qy - qz * qx), -1.0f, 1.0f));
  s.yaw_rad = std::atan2(2.0f * (w * qz + qx * qy), 1.0f - 2.0f * (qy * qy + qz * qz));
  s.gyro_x_rad_s = sensor(gyro_adr_);
  s.gyro_y_rad_s = sensor(gyro_adr_ + 1);
  s.gyro_z_rad_s = sensor(gyro_adr_ + 2);
  s.upright = upright_from_tilt(s.pitch_rad, s.roll_rad);
  s.fallen = fallen();
  s.height_m = height();
  s.forward_velocity_m_s = sensor(velocity_adr_);
  s.lateral_velocity_m_s = sensor(velocity_adr_ + 1);
  s.forward_progress_m = progress_m_;
  s.dt_s = static_cast<float>(world_.model()->opt.timestep);
  if (range_adr_ >= 0) {
    // HC-SR04: 2 cm to 4 m; MuJoCo reports -1 when the ray hits nothing.
    const float range = sensor(range_adr_);
    s.range_m = (range < 0.0f || range >= kRangeMaxM) ? kRangeMaxM : std::max(range, 0.02f);
  }
}

void MujocoBody::set_drift(const DriftProfile& profile, std::uint64_t seed) {
  drift_ = profile;
  roll_bias_rad_ = 0.0f;
  drift_random_.reseed(seed);
  double* force = world_.data()->xfrc_applied + 6 * base_body_;
  for (int i = 0; i < 6; ++i) force[i] = 0.0;
}

}  // namespace flocke
