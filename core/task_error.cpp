// Ball task prediction error.
#include "core/task_error.h"

#include <algorithm>
#include <cmath>

namespace flocke {

float BallTaskError::compute(bool ball_visible, float distance_m, float heading) {
  if (!ball_visible) return 0.0f;
  const float previous = state_.previous_distance_m;
  state_.previous_distance_m = distance_m;
  const float increase = previous >= 0.0f ? distance_m - previous : 0.0f;
  float error = (distance_m - 3.0f) / 3.0f;
  if (increase > 0.0f) error *= 2.0f;
  if (distance_m < 0.5f) error = increase > 0.0f ? 10.0f * increase : std::max(error, 0.0f);
  if (distance_m > 1.5f) error += 0.3f * std::abs(heading);
  return std::clamp(error, -2.0f, 2.0f);
}

}  // namespace flocke
