// Attitude from the MPU6050 as the Freenove kit computes it: a scalar Kalman filter on each
// raw channel (Q 0.001, R 0.1), then Mahony's complementary filter on the quaternion.
// Unlike the kit, the gyro is converted to rad/s before it is integrated (the kit integrates
// deg/s, a known quirk), and the integration step is the measured dt, not a fixed 2 ms;
// kp is per second so that kp * dt / 2 matches the kit's 100 * 0.001 at 50 Hz.
#pragma once

#include <algorithm>
#include <array>

#include "client/hardware/mpu6050.h"

namespace flocke::hardware {

// x' = x + K (z - x) with K from P' = P + Q, K = P' / (P' + R), P = (1 - K) P'.
class ScalarKalman {
 public:
  ScalarKalman(float q, float r) : q_(q), r_(r) {}
  float update(float measurement);

 private:
  float q_, r_;
  float p_ = 1.0f;
  float x_ = 0.0f;
  bool primed_ = false;
};

struct ImuFusionConfig {
  float kalman_q = 0.001f;
  float kalman_r = 0.1f;
  float mahony_kp_per_s = 10.0f;
  // The kit adds 0.002 of the error per update and integrates it over 2 ms; per second
  // squared that is 0.01 at 50 Hz.
  float mahony_ki_per_s2 = 0.01f;
};

struct ImuAngles {
  float pitch_deg = 0.0f;  // + = nose down (core/body_conventions.h)
  float roll_deg = 0.0f;   // + = right side down
  float yaw_deg = 0.0f;    // + = counter-clockwise from above; gyro-integrated, drifts
};

class ImuFusion {
 public:
  explicit ImuFusion(const ImuFusionConfig& config = {});

  // The first sample sets the attitude from gravity alone (no start-up transient).
  void update(const ImuSample& sample, float dt_s);
  ImuAngles angles() const;

 private:
  ImuFusionConfig config_;
  std::array<ScalarKalman, 6> filters_;
  std::array<float, 4> q_{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z: body to world
  std::array<float, 3> error_integral_{};
  bool initialised_ = false;
};

}  // namespace flocke::hardware
