// How long a session runs, as people give it: --steps N, or --duration 60s at a --rate.
// flocke-robot and flocke ab read it the same way.
#pragma once

#include <string>

namespace flocke::robot {

inline constexpr long kMaxSessionSteps = 10'000'000'000L;  // 1,600 days at 50 Hz
inline constexpr long kDefaultSessionSteps = 3000;

// "60s", "2m", "1h", "90" (seconds) -> seconds; NaN for anything else (or <= 0).
double parse_duration_s(const std::string& text);

// The session's steps: `steps` (> 0), or `duration` at `rate_hz`, or the default.
// Error(kInvalidArgument) for both given, a duration that is not one, a duration with rate 0,
// or a length outside 1 to kMaxSessionSteps steps.
long session_steps(long steps, const std::string& duration, double rate_hz);

}  // namespace flocke::robot
