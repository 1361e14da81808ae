// Upright measure shared by every body binding.
#include "core/body_conventions.h"

#include <algorithm>
#include <cmath>

namespace flocke {

float upright_from_tilt(float pitch_rad, float roll_rad) {
  constexpr float kTiltAtZero = 0.7853982f;  // 45 degrees
  const float tilt = std::sqrt(pitch_rad * pitch_rad + roll_rad * roll_rad);
  return std::max(0.0f, 1.0f - tilt / kTiltAtZero);
}

}  // namespace flocke
