// Climbing-fibre sources of the inferior olive. The CF names the direction a joint should
// have moved: CF on the push cell of actuator j depresses that cell's parallel fibres,
// its DCN is disinhibited, and the learnt correction on j becomes positive. So every
// source below puts its CF on the side whose motion would have reduced its error.
//
// Signs are derived for body_conventions.h (REP-103 body frame; roll + = right side
// down, pitch + = nose down, yaw + = CCW; joints anatomical: yaw + = foot outward,
// pitch + = leg swings forward, knee + = more flexion; steer + = left). The reference
// used other leg groupings (its roll sign split front/rear legs and its pitch sign
// left/right ones), so its per-leg signs are not copied.
#include "core/inferior_olive.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {

namespace {

float clampf(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }
float clip1(float x) { return clampf(x, -1.0f, 1.0f); }
// Decaying EMAs would sink into slow denormal floats after long calm; flush them.
float flush(float x) { return std::fabs(x) < 1e-20f ? 0.0f : x; }
float signf(float x) { return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f); }
bool is_front_leg(int leg) { return leg == kFrontLeft || leg == kFrontRight; }

// A signed error on one actuator: + goes to its push cell, - to its pull cell.
void add_pair(ClimbingFibres& cf, int actuator, float error) {
  float& push = cf[push_index(actuator)];
  float& pull = cf[pull_index(actuator)];
  push = std::max(push, std::max(0.0f, error));
  pull = std::max(pull, std::max(0.0f, -error));
}

void add_push(ClimbingFibres& cf, int actuator, float strength) {
  cf[push_index(actuator)] = std::max(cf[push_index(actuator)], strength);
}

void add_pull(ClimbingFibres& cf, int actuator, float strength) {
  cf[pull_index(actuator)] = std::max(cf[pull_index(actuator)], strength);
}

// Roll + (right side down) means the body falls towards -y. Feet moved towards -y catch
// it in swing and, in stance, push the body back towards +y: the right feet move out
// (yaw +), the left feet in (yaw -). Error on leg = -side_sign * roll.
float roll_sign(int leg) { return -side_sign(leg); }

// Lateral velocity + (to the left): feet towards +y brake the drift, left feet out,
// right feet in. Error on leg = side_sign * v_y.
float lateral_sign(int leg) { return side_sign(leg); }

// Yaw rate + (CCW) is braked by a clockwise torque: in stance the front feet move +y
// and the rear feet -y relative to the body, i.e. FL out, FR in, RL in, RR out.
float yaw_rate_sign(int leg) { return side_sign(leg) * (is_front_leg(leg) ? 1.0f : -1.0f); }

// Pitch + (nose down) means the body falls forward: every leg swings forward (pitch +),
// placing the feet under the falling front and, in stance, pushing the body back. All
// legs alike, since opposite front and rear swings would only push against each other.

}  // namespace

InferiorOlive::InferiorOlive(const InferiorOliveConfig& config, float standing_height_m)
    : config_(config), standing_height_m_(standing_height_m) {
  state_.forward_gain.fill(config.forward_gain_init);
  state_.heading_gain = config.heading_gain_init;
}

const ClimbingFibres& InferiorOlive::update(const Sensors& sensors,
                                            const MotorCommand& previous_command,
                                            float previous_steer, std::uint64_t step,
                                            float norepinephrine) {
  const InferiorOliveConfig& c = config_;
  State& s = state_;
  ClimbingFibres& cf = s.climbing_fibre;
  cf.fill(0.0f);

  if (!s.primed) {
    // The first sample only primes the differences; the vestibular reference too.
    s.previous_angular_velocity = {sensors.gyro_x_rad_s, sensors.gyro_y_rad_s,
                                   sensors.gyro_z_rad_s};
  } else {
    if (c.forward_model_period > 0 && step % static_cast<std::uint64_t>(c.forward_model_period) ==
                                          static_cast<std::uint64_t>(c.forward_model_phase)) {
      forward_model(sensors, previous_command);
    }
    navigation(sensors, previous_steer);
  }

  if (c.balance_period > 0 && step % static_cast<std::uint64_t>(c.balance_period) == 0) {
    balance(sensors);
  }

  // An unknown velocity (NaN, hardware without odometry) teaches nothing.
  if (c.velocity_period > 0 && std::isfinite(sensors.forward_velocity_m_s) &&
      step % static_cast<std::uint64_t>(c.velocity_period) == 0) {
    const float desired =
        std::max(c.desired_velocity_min, c.desired_velocity_per_ne * norepinephrine);
    const float error = clampf(1.0f - sensors.forward_velocity_m_s / desired, 0.0f, 1.0f);
    if (error > c.cf_threshold) {
      for (int a = 0; a < kMotorCount; ++a) {
        add_push(cf, a, c.velocity_push_gain * error);
        add_pull(cf, a, c.velocity_pull_gain * error);
      }
    }
  }

  obstacle(sensors.range_m);

  for (float& x : cf) x = clampf(x, 0.0f, 1.0f);
  s.previous_joint_angle = sensors.joint_angle_rad;
  s.previous_yaw = sensors.yaw_rad;
  s.primed = 1;
  return cf;
}

void InferiorOlive::balance(const Sensors& sensors) {
  const InferiorOliveConfig& c = config_;
  State& s = state_;
  ClimbingFibres& cf = s.climbing_fibre;

  const float roll = clip1(sensors.roll_rad / c.roll_scale);
  if (std::fabs(roll) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kYaw), roll_sign(leg) * roll * c.roll_gain);
    }
  }

  const float pitch = clip1(sensors.pitch_rad / c.pitch_scale);
  if (std::fabs(pitch) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kPitch), pitch * c.pitch_gain);
    }
  }

  // Sunk body: extend the legs, which in our joint space is knee - (less flexion).
  // Skipped where the height is unknown (hardware).
  if (std::isfinite(sensors.height_m)) {
    const float low =
        clampf((c.low_height_fraction * standing_height_m_ - sensors.height_m) / c.height_scale_m,
               0.0f, 1.0f);
    if (low > c.cf_threshold) {
      for (int leg = 0; leg < kLegCount; ++leg) {
        add_pull(cf, joint_index(leg, kKnee), c.height_gain * low);
      }
    }
  }

  const float yaw_rate = clip1(sensors.gyro_z_rad_s / c.yaw_rate_scale);
  if (std::fabs(yaw_rate) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kYaw), yaw_rate_sign(leg) * yaw_rate * c.yaw_rate_gain);
    }
  }

  const float lateral = std::isfinite(sensors.lateral_velocity_m_s)
                            ? clip1(sensors.lateral_velocity_m_s / c.lateral_scale)
                            : 0.0f;
  if (std::fabs(lateral) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kYaw), lateral_sign(leg) * lateral * c.lateral_gain);
    }
  }

  // Vestibular: angular acceleration between pulses predicts a tilt before the angle
  // shows it; same patterns as roll and pitch (gyro x, y share their signs).
  const std::array<float, 3> omega = {sensors.gyro_x_rad_s, sensors.gyro_y_rad_s,
                                      sensors.gyro_z_rad_s};
  for (int axis = 0; axis < 3; ++axis) {
    const float accel = omega[axis] - s.previous_angular_velocity[axis];
    s.angular_acceleration_ema[axis] = flush(c.vestibular_decay * s.angular_acceleration_ema[axis] +
                                             (1.0f - c.vestibular_decay) * accel);
  }
  s.previous_angular_velocity = omega;
  const float roll_accel = clip1(s.angular_acceleration_ema[0] / c.vestibular_scale);
  const float pitch_accel = clip1(s.angular_acceleration_ema[1] / c.vestibular_scale);
  s.vestibular_error = std::fabs(roll_accel) + std::fabs(pitch_accel);
  if (std::fabs(roll_accel) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kYaw), roll_sign(leg) * roll_accel * c.vestibular_roll_gain);
    }
  }
  if (std::fabs(pitch_accel) > c.cf_threshold) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      add_pair(cf, joint_index(leg, kPitch), pitch_accel * c.vestibular_pitch_gain);
    }
  }
}

void InferiorOlive::forward_model(const Sensors& sensors, const MotorCommand& previous_command) {
  const InferiorOliveConfig& c = config_;
  State& s = state_;
  float abs_sum = 0.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    const float u = previous_command.u[j];
    const float actual = sensors.joint_angle_rad[j] - s.previous_joint_angle[j];
    const float error = actual - s.forward_gain[j] * u;
    // Least-mean-squares step on the gain: moves k towards actual / u.
    s.forward_gain[j] = clampf(s.forward_gain[j] + c.forward_gain_rate * error * signf(u),
                               c.forward_gain_min, c.forward_gain_max);
    abs_sum += std::fabs(error);
    const float strength =
        c.forward_cf_gain * clampf(std::fabs(error) / c.forward_error_scale, 0.0f, 1.0f);
    if (strength > c.cf_threshold) {
      // Joint went further + than predicted: it should have been pulled back.
      if (error > 0.0f) {
        add_pull(s.climbing_fibre, j, strength);
      } else {
        add_push(s.climbing_fibre, j, strength);
      }
    }
  }
  s.forward_error_mean = abs_sum / static_cast<float>(kMotorCount);
}

void InferiorOlive::navigation(const Sensors& sensors, float previous_steer) {
  const InferiorOliveConfig& c = config_;
  State& s = state_;
  if (!(std::fabs(previous_steer) > c.steer_min)) return;
  // The heading change is the robot's own yaw change / pi (+ = turned left), which has
  // the sign of steer + = left, so the gain h is positive. (The reference compared the
  // target's relative heading with + = right steering, where the two also agree; with
  // our steer sign that heading would move against the steer.) Yaw also exists when no
  // target is in sight.
  constexpr float kPi = 3.14159265f;
  const float turned = std::remainder(sensors.yaw_rad - s.previous_yaw, 2.0f * kPi) / kPi;
  const float direction = signf(previous_steer);
  const float error = previous_steer * s.heading_gain - turned;  // predicted - actual
  // LMS towards actual / steer. (The reference adds error * sign, which drives h away
  // from the real gain to a bound; we descend the squared error instead.)
  s.heading_gain = clampf(s.heading_gain - c.heading_gain_rate * error * direction,
                          c.heading_gain_min, c.heading_gain_max);
  s.navigation_error = clip1(error);
  // Turning less than predicted (in the steered direction) raises the VOR gain. Taken
  // relative to the steer direction so a right turn is judged like a left one.
  s.vor_modulation =
      flush(clampf(c.vor_decay * s.vor_modulation + c.vor_rate * clip1(error * direction),
                   -c.vor_limit, c.vor_limit));
}

void InferiorOlive::obstacle(float range_m) {
  const InferiorOliveConfig& c = config_;
  State& s = state_;
  ClimbingFibres& cf = s.climbing_fibre;
  s.obstacle_cf = 0.0f;
  if (!obstacle_within(range_m)) return;

  // Push much stronger than pull: equal CF would teach equal push and pull cells and
  // cancel in the push-minus-pull correction.
  if (range_m < c.collision_m) {
    for (int a = 0; a < kMotorCount; ++a) {
      add_push(cf, a, c.collision_push);
      add_pull(cf, a, c.collision_pull);
    }
    s.obstacle_cf = c.collision_push;
  } else if (range_m < c.danger_m) {
    const float danger =
        c.danger_gain * clampf((c.danger_m - range_m) / c.danger_span_m, 0.0f, 1.0f);
    for (int a = 0; a < kMotorCount; ++a) {
      add_push(cf, a, danger);
      add_pull(cf, a, c.danger_pull_ratio * danger);
    }
    s.obstacle_cf = danger;
  } else if (range_m < c.warning_m) {
    // Early warning on the front legs' yaw joints only (as the reference; symmetric,
    // it widens the front stance rather than choosing a turn side).
    const float warn =
        c.warning_gain * clampf((c.warning_m - range_m) / c.warning_span_m, 0.0f, 1.0f);
    for (int leg : {kFrontLeft, kFrontRight}) {
      add_push(cf, joint_index(leg, kYaw), warn);
      add_pull(cf, joint_index(leg, kYaw), c.warning_pull_ratio * warn);
    }
    s.obstacle_cf = warn;
  }
}

void InferiorOlive::reset_episode() {
  state_.primed = 0;
  state_.angular_acceleration_ema = {};
  state_.climbing_fibre.fill(0.0f);
  state_.obstacle_cf = 0.0f;
}

void InferiorOliveConfig::validate() const {
  ConfigCheck check("olive");
  check.non_negative("cf_threshold", cf_threshold);
  // A period of 0 switches its source off (update() fires only for a period > 0).
  check.at_least("balance_period", balance_period, 0)
      .at_least("velocity_period", velocity_period, 0)
      .at_least("forward_model_period", forward_model_period, 0)
      .at_least("forward_model_phase", forward_model_phase, 0);
  if (forward_model_period > 0) {
    check.below("forward_model_phase", forward_model_phase, "forward_model_period",
                forward_model_period);
  }
  check.positive("roll_scale", roll_scale)
      .finite_non_negative("roll_gain", roll_gain)
      .positive("pitch_scale", pitch_scale)
      .finite_non_negative("pitch_gain", pitch_gain)
      .in_range("low_height_fraction", low_height_fraction, 0, 1)
      .positive("height_scale_m", height_scale_m)
      .finite_non_negative("height_gain", height_gain)
      .positive("yaw_rate_scale", yaw_rate_scale)
      .finite_non_negative("yaw_rate_gain", yaw_rate_gain)
      .positive("lateral_scale", lateral_scale)
      .finite_non_negative("lateral_gain", lateral_gain)
      .in_range("vestibular_decay", vestibular_decay, 0, 1)
      .positive("vestibular_scale", vestibular_scale)
      .finite_non_negative("vestibular_roll_gain", vestibular_roll_gain)
      .finite_non_negative("vestibular_pitch_gain", vestibular_pitch_gain);
  check.positive("desired_velocity_min", desired_velocity_min)
      .finite_non_negative("desired_velocity_per_ne", desired_velocity_per_ne)
      .finite_non_negative("velocity_push_gain", velocity_push_gain)
      .finite_non_negative("velocity_pull_gain", velocity_pull_gain);
  check.finite("forward_gain_init", forward_gain_init)
      .in_range("forward_gain_rate", forward_gain_rate, 0, 1)
      .non_negative("forward_gain_min", forward_gain_min)
      .finite("forward_gain_max", forward_gain_max)
      .not_above("forward_gain_min", forward_gain_min, "forward_gain_max", forward_gain_max)
      .not_above("forward_gain_min", forward_gain_min, "forward_gain_init", forward_gain_init)
      .not_above("forward_gain_init", forward_gain_init, "forward_gain_max", forward_gain_max)
      .positive("forward_error_scale", forward_error_scale)
      .finite_non_negative("forward_cf_gain", forward_cf_gain);
  check.finite("heading_gain_init", heading_gain_init)
      .in_range("heading_gain_rate", heading_gain_rate, 0, 1)
      .non_negative("heading_gain_min", heading_gain_min)
      .finite("heading_gain_max", heading_gain_max)
      .not_above("heading_gain_min", heading_gain_min, "heading_gain_max", heading_gain_max)
      .not_above("heading_gain_min", heading_gain_min, "heading_gain_init", heading_gain_init)
      .not_above("heading_gain_init", heading_gain_init, "heading_gain_max", heading_gain_max)
      .non_negative("steer_min", steer_min)
      .in_range("vor_decay", vor_decay, 0, 1)
      .in_range("vor_rate", vor_rate, 0, 1)
      .non_negative("vor_limit", vor_limit)
      .finite("vor_limit", vor_limit);
  // The zones are tested nearest first: collision <= danger <= warning.
  check.non_negative("collision_m", collision_m)
      .finite("danger_m", danger_m)
      .finite("warning_m", warning_m)
      .not_above("collision_m", collision_m, "danger_m", danger_m)
      .not_above("danger_m", danger_m, "warning_m", warning_m)
      .in_range("collision_push", collision_push, 0, 1)
      .in_range("collision_pull", collision_pull, 0, 1)
      .finite_non_negative("danger_gain", danger_gain)
      .positive("danger_span_m", danger_span_m)
      .in_range("danger_pull_ratio", danger_pull_ratio, 0, 1)
      .finite_non_negative("warning_gain", warning_gain)
      .positive("warning_span_m", warning_span_m)
      .in_range("warning_pull_ratio", warning_pull_ratio, 0, 1);
}

}  // namespace flocke
