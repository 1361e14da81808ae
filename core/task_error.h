// The ball task's prediction error (reference §6): how far the ball is from where the
// brain wants it, which replaces the world-model error and drives the vision boost.
#pragma once

namespace flocke {

struct BallTaskErrorState {
  float previous_distance_m = -1.0f;  // < 0: no ball seen yet
};

class BallTaskError {
 public:
  // TPE = (d - 3) / 3, doubled when the ball got farther; within 0.5 m at least 0, or
  // 10 x the increase when it got farther; + 0.3 |heading| beyond 1.5 m; clipped to +-2.
  float compute(bool ball_visible, float distance_m, float heading);
  void reset() { state_ = {}; }

  const BallTaskErrorState& state() const { return state_; }
  BallTaskErrorState& mutable_state() { return state_; }

 private:
  BallTaskErrorState state_;
};

}  // namespace flocke
