// Scalar Kalman smoothing and the Mahony attitude filter.
#include "client/hardware/imu_fusion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace flocke::hardware {

float ScalarKalman::update(float z) {
  if (!std::isfinite(z)) return x_;
  if (!primed_) {
    x_ = z;
    primed_ = true;
    return x_;
  }
  const float p = p_ + q_;
  const float k = p / (p + r_);
  x_ += k * (z - x_);
  p_ = (1.0f - k) * p;
  return x_;
}

ImuFusion::ImuFusion(const ImuFusionConfig& c)
    : config_(c), filters_{ScalarKalman(c.kalman_q, c.kalman_r),
                           ScalarKalman(c.kalman_q, c.kalman_r),
                           ScalarKalman(c.kalman_q, c.kalman_r),
                           ScalarKalman(c.kalman_q, c.kalman_r),
                           ScalarKalman(c.kalman_q, c.kalman_r),
                           ScalarKalman(c.kalman_q, c.kalman_r)} {}

void ImuFusion::update(const ImuSample& sample, float dt_s) {
  constexpr float kRadPerDeg = std::numbers::pi_v<float> / 180.0f;
  float a[3], g[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = filters_[i].update(sample.accel_g[i]);
    g[i] = filters_[3 + i].update(sample.gyro_deg_s[i]) * kRadPerDeg;
  }
  const float norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  auto& q = q_;
  if (!initialised_ && norm > 0.1f) {
    // Roll and pitch of gravity, yaw 0.
    const float roll = std::atan2(a[1], a[2]);
    const float pitch = std::atan2(-a[0], std::sqrt(a[1] * a[1] + a[2] * a[2]));
    const float cr = std::cos(roll / 2), sr = std::sin(roll / 2);
    const float cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
    q = {cr * cp, sr * cp, cr * sp, -sr * sp};
    initialised_ = true;
    return;
  }
  if (!(dt_s > 0.0f) || !std::isfinite(dt_s)) return;
  if (norm > 0.1f && std::isfinite(norm)) {
    const float ax = a[0] / norm, ay = a[1] / norm, az = a[2] / norm;
    // Gravity's direction in the body frame as the quaternion sees it.
    const float vx = 2.0f * (q[1] * q[3] - q[0] * q[2]);
    const float vy = 2.0f * (q[0] * q[1] + q[2] * q[3]);
    const float vz = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3];
    const float e[3] = {ay * vz - az * vy, az * vx - ax * vz, ax * vy - ay * vx};
    for (int i = 0; i < 3; ++i) {
      error_integral_[i] += config_.mahony_ki_per_s2 * e[i] * dt_s;
      g[i] += config_.mahony_kp_per_s * e[i] + error_integral_[i];
    }
  }
  const float half_dt = 0.5f * dt_s;
  const std::array<float, 4> p = q;
  q[0] += (-p[1] * g[0] - p[2] * g[1] - p[3] * g[2]) * half_dt;
  q[1] += (p[0] * g[0] + p[2] * g[2] - p[3] * g[1]) * half_dt;
  q[2] += (p[0] * g[1] - p[1] * g[2] + p[3] * g[0]) * half_dt;
  q[3] += (p[0] * g[2] + p[1] * g[1] - p[2] * g[0]) * half_dt;
  const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (qn > 0.0f && std::isfinite(qn)) {
    for (float& c : q) c /= qn;
  } else {
    q = {1.0f, 0.0f, 0.0f, 0.0f};
    initialised_ = false;
  }
}

ImuAngles ImuFusion::angles() const {
  constexpr float kDegPerRad = 180.0f / std::numbers::pi_v<float>;
  const auto& q = q_;
  const float sin_pitch = std::clamp(2.0f * (q[0] * q[2] - q[1] * q[3]), -1.0f, 1.0f);
  return {
      std::asin(sin_pitch) * kDegPerRad,
      std::atan2(2.0f * (q[0] * q[1] + q[2] * q[3]), 1.0f - 2.0f * (q[1] * q[1] + q[2] * q[2])) *
          kDegPerRad,
      std::atan2(2.0f * (q[1] * q[2] + q[0] * q[3]), 1.0f - 2.0f * (q[2] * q[2] + q[3] * q[3])) *
          kDegPerRad};
}

}  // namespace flocke::hardware
