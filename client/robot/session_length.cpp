// Session lengths.
#include "client/robot/session_length.h"

#include <fmt/core.h>

#include <cmath>

#include "proto/error.h"

namespace flocke::robot {

double parse_duration_s(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nan("");
  }
  const std::string unit = text.substr(used);
  const double scale = unit.empty() || unit == "s" ? 1.0
                       : unit == "m"               ? 60.0
                       : unit == "h"               ? 3600.0
                                                   : 0.0;
  if (scale == 0.0 || !std::isfinite(value) || value <= 0.0) return std::nan("");
  return value * scale;
}

long session_steps(long steps, const std::string& duration, double rate_hz) {
  if (!duration.empty() && steps > 0)
    throw Error(ErrorKind::kInvalidArgument, "give --duration or --steps, not both");
  if (duration.empty()) return steps > 0 ? steps : kDefaultSessionSteps;
  const double seconds = parse_duration_s(duration);
  if (!std::isfinite(seconds))
    throw Error(ErrorKind::kInvalidArgument,
                "--duration '" + duration + "' is not a duration (60s, 2m, 1h)");
  if (rate_hz <= 0.0)
    throw Error(ErrorKind::kInvalidArgument,
                "--duration needs a --rate above 0 (with --rate 0 give --steps)");
  const double wanted = seconds * rate_hz;
  if (!(wanted >= 1.0 && wanted <= static_cast<double>(kMaxSessionSteps))) {
    throw Error(
        ErrorKind::kInvalidArgument,
        fmt::format("--duration {} at --rate {} is {:.3g} steps: a session is 1 to {} steps",
                    duration, rate_hz, wanted, kMaxSessionSteps));
  }
  return std::lround(wanted);
}

}  // namespace flocke::robot
