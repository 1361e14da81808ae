// The avoidance microzone: range cells -> one Purkinje cell -> nucleus -> turn.
#include "core/avoidance_microzone.h"

#include <algorithm>
#include <cmath>

#include "core/body_conventions.h"
#include "core/config_check.h"

namespace flocke {

float AvoidanceMicrozone::update(float range_m, float climbing_fibre) {
  const Config& c = config_;
  State& s = state_;
  const bool in_range = obstacle_within(range_m, c.range_max_m);
  const float cf = std::clamp(climbing_fibre, 0.0f, 1.0f);
  float active = 0.0f, purkinje = 0.0f;
  for (int k = 0; k < kRangeCellCount; ++k) {
    float rate = 0.0f;
    if (in_range) {
      const float offset =
          (range_m - (c.first_centre_m + c.centre_spacing_m * k)) / c.tuning_width_m;
      rate = std::exp(-0.5f * offset * offset);
      if (rate < 1e-6f) rate = 0.0f;  // far cells exactly silent (no denormal creep)
    }
    s.eligibility[k] = c.eligibility_decay * s.eligibility[k] + (1.0f - c.eligibility_decay) * rate;
    if (s.eligibility[k] < 1e-12f) s.eligibility[k] = 0.0f;
    float w = s.weight[k];
    if (cf > 0.0f) {
      w -= c.ltd_rate * cf * s.eligibility[k];  // what preceded the reflex is depressed
    } else {
      w += c.ltp_rate * rate * (1.0f - w);  // seen without a reflex: slowly extinguished
    }
    s.weight[k] = std::clamp(w, 0.0f, 1.0f);
    active += rate;
    purkinje += s.weight[k] * rate;
  }
  // The Purkinje cell's activity relative to its naive level: a pause disinhibits the
  // nucleus. Scaled by how strongly any range cell responds (nothing seen, no turn).
  s.response = active > 0.0f ? (1.0f - purkinje / active) * std::min(1.0f, active) : 0.0f;
  return c.turn_gain * s.response;
}

void AvoidanceMicrozoneConfig::validate() const {
  ConfigCheck("avoidance")
      .finite("first_centre_m", first_centre_m)
      .positive("centre_spacing_m", centre_spacing_m)
      .positive("tuning_width_m", tuning_width_m)
      .non_negative("range_max_m", range_max_m)
      .in_range("eligibility_decay", eligibility_decay, 0, 1)
      .in_range("ltd_rate", ltd_rate, 0, 1)
      .in_range("ltp_rate", ltp_rate, 0, 1)
      .finite_non_negative("turn_gain", turn_gain);
}

}  // namespace flocke
