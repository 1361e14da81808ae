// Run-and-tumble phototaxis (bacterial chemotaxis on a light gradient, reference §6):
// RUN straight, longer while the light gets brighter; then SNIFF (sample the light); then
// TUMBLE (turn towards it) when it is bright enough and clearly off to one side.
#pragma once

namespace flocke {

enum class TumblePhase : int { kRun = 0, kSniff = 1, kTumble = 2 };

struct RunAndTumbleConfig {
  int run_steps = 40;       // a run's base length
  float run_growth = 1.5f;  // a run that brightened the light is followed by a longer one
  int max_run_steps = 120;
  float rise_threshold = 0.02f;  // brightness gain over a run that counts as "rose"
  // The reference does not give SNIFF a length; a few steps average out camera noise.
  int sniff_steps = 5;
  int tumble_steps = 12;
  float tumble_gain = 0.5f;             // steer increment 0.5 o per tumble step
  float tumble_min_brightness = 0.10f;  // tumble only with light this bright ...
  float tumble_min_offset = 0.15f;      // ... and this far off to one side (|o|)
  float offset_dead_zone = 0.05f;       // o = clip(heading) * brightness, 0 below this

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct RunAndTumbleState {
  TumblePhase phase = TumblePhase::kRun;
  int steps_in_phase = 0;
  int run_length = 40;                // steps of the current run
  float run_start_brightness = 0.0f;  // recorded on a run's first step
  float sniff_brightness_sum = 0.0f;
  float sniff_offset_sum = 0.0f;
  int tumble_count = 0;  // tumble events since the start (saturates at INT_MAX)
};

// Deterministic: it turns only towards a seen light (the reference's directed tumble), so
// it needs no random generator; with no usable direction it simply runs on.
class RunAndTumble {
 public:
  using Config = RunAndTumbleConfig;
  using State = RunAndTumbleState;

  explicit RunAndTumble(const Config& config = {}) : config_(config) {
    state_.run_length = config_.run_steps;
  }

  // One control step with the light sensor's brightness [0, 1] and heading [-1, 1]
  // (> 0 = light on the left). Returns the steer increment (> 0 = left), 0 except while
  // tumbling.
  float update(float brightness, float heading);

  TumblePhase phase() const { return state_.phase; }
  int tumble_count() const { return state_.tumble_count; }
  void reset() {
    state_ = State{};
    state_.run_length = config_.run_steps;
  }

  const Config& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  void enter(TumblePhase phase);

  Config config_;
  State state_;
};

}  // namespace flocke
