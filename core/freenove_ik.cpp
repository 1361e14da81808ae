// Freenove leg inverse kinematics, servo mapping and anatomical conversion.
#include "core/freenove_ik.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr float kRadPerDegF = static_cast<float>(kPi / 180.0);

// Python's round(): to nearest, ties to even (the default floating-point rounding mode).
double round_to(double value, double step) { return std::nearbyint(value / step) * step; }

}  // namespace

FreenoveIk::FreenoveIk(const FreenoveIkConfig& config) : config_(config) {
  for (int leg = 0; leg < kLegCount; ++leg) stand_angles_[leg] = solve(stand_point(leg));
}

FootPointMm FreenoveIk::stand_point(int leg) const {
  FootPointMm p = config_.stand_left;
  p.z_mm = is_left_leg(leg) ? p.z_mm : -p.z_mm;
  return p;
}

FreenoveLegAngles FreenoveIk::solve(const FootPointMm& foot) const {
  // Double precision so the kit's 0.01 rounding of the arguments falls as in Python.
  const double x = foot.x_mm, y = foot.y_mm, z = foot.z_mm;
  const double l1 = config_.l1_mm, l2 = config_.l2_mm, l3 = config_.l3_mm;
  const bool kit = config_.round_like_kit;
  auto argument = [kit](double value) {
    value = std::clamp(value, -1.0, 1.0);
    return kit ? round_to(value, 0.01) : value;
  };

  const double a = kPi / 2.0 - std::atan2(z, y);
  const double dz = z - l1 * std::cos(a);
  const double dy = y - l1 * std::sin(a);
  const double l23 = std::max(1e-9, std::sqrt(dz * dz + dy * dy + x * x));
  const double b = std::asin(argument(x / l23)) -
                   std::acos(argument((l2 * l2 + l23 * l23 - l3 * l3) / (2.0 * l2 * l23)));
  const double c = kPi - std::acos(argument((l2 * l2 + l3 * l3 - l23 * l23) / (2.0 * l2 * l3)));

  auto degrees = [kit](double radians) {
    const double deg = radians * kDegPerRad;
    return static_cast<float>(kit ? std::nearbyint(deg) : deg);
  };
  return {degrees(a), degrees(b), degrees(c)};
}

FootPointMm FreenoveIk::foot_point(const FreenoveLegAngles& angles) const {
  const double a = angles.a_deg / kDegPerRad;
  const double b = angles.b_deg / kDegPerRad;
  const double c = angles.c_deg / kDegPerRad;
  // The first link lies along the leg plane's down ray; thigh and shank swing in that
  // plane, the shank turned by c from the thigh toward +x.
  const double along =
      config_.l1_mm + config_.l2_mm * std::cos(b) + config_.l3_mm * std::cos(b + c);
  const double forward = config_.l2_mm * std::sin(b) + config_.l3_mm * std::sin(b + c);
  return {static_cast<float>(forward), static_cast<float>(along * std::sin(a)),
          static_cast<float>(along * std::cos(a))};
}

std::array<float, kJointsPerLeg> FreenoveIk::joint_offsets_rad(
    int leg, const FreenoveLegAngles& angles) const {
  const FreenoveLegAngles& stand = stand_angles_[leg];
  // a grows as the foot moves toward -z: outward for right legs, inward for left legs.
  const float outward_deg = side_sign(leg) * (stand.a_deg - angles.a_deg);
  return {outward_deg * kRadPerDegF, (angles.b_deg - stand.b_deg) * kRadPerDegF,
          (angles.c_deg - stand.c_deg) * kRadPerDegF};
}

FreenoveLegAngles FreenoveIk::angles_from_offsets(
    int leg, const std::array<float, kJointsPerLeg>& offsets) const {
  const FreenoveLegAngles& stand = stand_angles_[leg];
  const float deg_per_rad = static_cast<float>(kDegPerRad);
  return {stand.a_deg - side_sign(leg) * offsets[kYaw] * deg_per_rad,
          stand.b_deg + offsets[kPitch] * deg_per_rad, stand.c_deg + offsets[kKnee] * deg_per_rad};
}

std::array<float, kJointsPerLeg> FreenoveIk::servo_angles_deg(int leg,
                                                              const FreenoveLegAngles& angles) {
  const bool left = is_left_leg(leg);
  const float pitch = left ? 90.0f - angles.b_deg : 90.0f + angles.b_deg;
  const float knee = left ? angles.c_deg : 180.0f - angles.c_deg;
  return {std::clamp(angles.a_deg, 0.0f, 180.0f), std::clamp(pitch, 0.0f, 180.0f),
          std::clamp(knee, 0.0f, 180.0f)};
}

void FreenoveIk::write_servo_frame(int leg, const FreenoveLegAngles& angles,
                                   FreenoveServoFrame& frame) {
  const std::array<float, kJointsPerLeg> servo = servo_angles_deg(leg, angles);
  for (int kind = 0; kind < kJointsPerLeg; ++kind) {
    frame[kFreenoveServoChannel[leg][kind]] = servo[kind];
  }
}

void FreenoveIkConfig::validate(std::string_view part) const {
  ConfigCheck(part)
      .finite_non_negative("l1_mm", l1_mm)
      .positive("l2_mm", l2_mm)
      .finite("l2_mm", l2_mm)
      .positive("l3_mm", l3_mm)
      .finite("l3_mm", l3_mm)
      .finite("stand_left.x_mm", stand_left.x_mm)
      .finite("stand_left.y_mm", stand_left.y_mm)
      .finite("stand_left.z_mm", stand_left.z_mm);
}

}  // namespace flocke
