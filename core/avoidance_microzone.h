// A cerebellar microzone that learns to turn away from obstacles before the reflex has
// to (feedback-error learning, Kawato): the innate turn reflex's output is its climbing
// fibre, so the range readings that came shortly before a reflex turn are depressed at
// the Purkinje cell, the disinhibited nucleus turns the robot, and with experience the
// turn starts earlier and harder. The sonar range reaches it as a population of range
// cells (Gaussian tuning), standing in for the granule cells' expansion recoding.
#pragma once

#include <array>

namespace flocke {

inline constexpr int kRangeCellCount = 16;

struct AvoidanceMicrozoneConfig {
  float first_centre_m = 0.05f;  // range cell k is tuned to first + k * spacing
  float centre_spacing_m = 0.05f;
  float tuning_width_m = 0.04f;      // Gaussian sigma
  float range_max_m = 4.0f;          // >= this (or < 0): nothing in range, every cell silent
  float eligibility_decay = 0.995f;  // per control step: ~1 s of history at 5 ms
  // Slow enough that avoidance is learnt over trials, not within the first approach (at
  // 0.01 a fresh brain's first trial already turned away, so nothing could show learning,
  // nor a loaded brain gain over a fresh one); extinction is 20 times slower still.
  float ltd_rate = 0.001f;    // per step of full climbing fibre, times eligibility
  float ltp_rate = 0.00005f;  // extinction: active without a climbing fibre, back to 1
  float turn_gain = 0.5f;     // steer of a fully disinhibited nucleus

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct AvoidanceMicrozoneState {
  std::array<float, kRangeCellCount> weight{};       // range cell -> Purkinje, 1 = naive
  std::array<float, kRangeCellCount> eligibility{};  // decayed recent activity
  float response = 0.0f;                             // nucleus output of the last update, 0..1
};

class AvoidanceMicrozone {
 public:
  using Config = AvoidanceMicrozoneConfig;
  using State = AvoidanceMicrozoneState;

  explicit AvoidanceMicrozone(const Config& config = {}) : config_(config) {
    state_.weight.fill(1.0f);
  }

  // One control step: `range_m` the sonar reading, `climbing_fibre` 0..1 the innate
  // reflex's turn this step (its magnitude over its gain). Returns the learnt turn's
  // magnitude (>= 0, in steer units); the caller gives it the reflex's direction.
  float update(float range_m, float climbing_fibre);

  // Episode boundary: the eligibility of the last approach is dropped, weights stay.
  void reset_episode() {
    state_.eligibility.fill(0.0f);
    state_.response = 0.0f;
  }

  float response() const { return state_.response; }
  const Config& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  Config config_;
  State state_;
};

}  // namespace flocke
