// A hardware drift profile (reference section 8): the yaw drift and roll bias a real
// robot shows, read from JSON and applied to the simulated base before each physics step.
#pragma once

#include <filesystem>
#include <string>

#include "proto/error.h"

namespace flocke {

struct DriftProfile {
  float yaw_rate_deg_per_s = 0.0f;
  float yaw_noise_std_deg_per_s = 0.0f;
  float yaw_max_rate_deg_per_s = 0.0f;  // |rate + noise| is clipped to this
  bool yaw_accelerates_under_load = false;
  float roll_mean_deg = 0.0f;
  float roll_noise_std_deg = 0.0f;
  bool enabled = false;
};

// {"yaw_drift": {"rate_deg_per_s", "noise_std_deg_per_s", "accelerates_under_load",
//  "max_rate_deg_per_s"}, "roll_bias": {"mean_deg", "noise_std_deg"}, "servo_asymmetry": ...}
// Throws Error naming the file and the problem.
DriftProfile load_drift_profile(const std::filesystem::path& path);

}  // namespace flocke
