// Drift profile parsing.
#include "models/drift_profile.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace flocke {
namespace {

float number(const nlohmann::json& object, const char* key, const std::filesystem::path& path,
             const char* section) {
  if (!object.contains(key)) return 0.0f;
  const auto& value = object.at(key);
  if (!value.is_number()) {
    throw Error(ErrorKind::kInvalidArgument,
                path.string() + ": " + section + "." + key + " must be a number");
  }
  return value.get<float>();
}

}  // namespace

DriftProfile load_drift_profile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kNotFound, path.string() + ": cannot open drift profile");
  nlohmann::json json;
  try {
    in >> json;
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(ErrorKind::kInvalidArgument, path.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!json.is_object())
    throw Error(ErrorKind::kInvalidArgument, path.string() + ": a drift profile is a JSON object");
  DriftProfile profile;
  profile.enabled = true;
  if (json.contains("yaw_drift")) {
    const auto& yaw = json.at("yaw_drift");
    if (!yaw.is_object())
      throw Error(ErrorKind::kInvalidArgument, path.string() + ": yaw_drift must be an object");
    profile.yaw_rate_deg_per_s = number(yaw, "rate_deg_per_s", path, "yaw_drift");
    profile.yaw_noise_std_deg_per_s = number(yaw, "noise_std_deg_per_s", path, "yaw_drift");
    profile.yaw_max_rate_deg_per_s = number(yaw, "max_rate_deg_per_s", path, "yaw_drift");
    if (yaw.contains("accelerates_under_load")) {
      if (!yaw.at("accelerates_under_load").is_boolean()) {
        throw Error(ErrorKind::kInvalidArgument,
                    path.string() + ": yaw_drift.accelerates_under_load must be true or false");
      }
      profile.yaw_accelerates_under_load = yaw.at("accelerates_under_load").get<bool>();
    }
  }
  if (json.contains("roll_bias")) {
    const auto& roll = json.at("roll_bias");
    if (!roll.is_object())
      throw Error(ErrorKind::kInvalidArgument, path.string() + ": roll_bias must be an object");
    profile.roll_mean_deg = number(roll, "mean_deg", path, "roll_bias");
    profile.roll_noise_std_deg = number(roll, "noise_std_deg", path, "roll_bias");
  }
  if (profile.yaw_noise_std_deg_per_s < 0.0f || profile.roll_noise_std_deg < 0.0f) {
    throw Error(ErrorKind::kInvalidArgument,
                path.string() + ": noise standard deviations must not be negative");
  }
  if (profile.yaw_max_rate_deg_per_s == 0.0f)
    profile.yaw_max_rate_deg_per_s =
        std::abs(profile.yaw_rate_deg_per_s) + 3.0f * profile.yaw_noise_std_deg_per_s;
  return profile;
}

}  // namespace flocke
