// Field checks of the parts' configurations.
#include "core/config_check.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "proto/error.h"

namespace flocke {

std::string config_value_text(double value) {
  if (std::isnan(value)) return "nan";
  // Whole numbers (counts, steps, the bounds 0 and 1) as integers: 600000, not 6e+05.
  if (std::fabs(value) < 1e15 && value == std::trunc(value)) {
    return std::to_string(static_cast<long long>(value));
  }
  char text[64];
  std::to_chars_result end;
  const bool fits_float = std::fabs(value) <= std::numeric_limits<float>::max();
  if (fits_float && static_cast<double>(static_cast<float>(value)) == value) {
    end = std::to_chars(text, text + sizeof text, static_cast<float>(value));
  } else {
    end = std::to_chars(text, text + sizeof text, value);
  }
  return std::string(text, end.ptr);
}

void ConfigCheck::fail(std::string_view field, std::string_view value,
                       std::string_view rule) const {
  std::string message = part_;
  message += '.';
  message += field;
  message += " = ";
  message += value;
  message += ": must ";
  message += rule;
  throw Error(ErrorKind::kInvalidArgument, message);
}

ConfigCheck& ConfigCheck::require(bool ok, std::string_view field, double value,
                                  std::string_view rule) {
  if (!ok) fail(field, config_value_text(value), rule);
  return *this;
}

ConfigCheck& ConfigCheck::finite(std::string_view field, double value) {
  return require(std::isfinite(value), field, value, "be finite");
}

ConfigCheck& ConfigCheck::positive(std::string_view field, double value) {
  return require(value > 0.0, field, value, "be > 0");
}

ConfigCheck& ConfigCheck::non_negative(std::string_view field, double value) {
  return require(value >= 0.0, field, value, "be >= 0");
}

ConfigCheck& ConfigCheck::finite_non_negative(std::string_view field, double value) {
  return non_negative(field, value).finite(field, value);
}

ConfigCheck& ConfigCheck::not_below(std::string_view field, double value, double lo) {
  return require(value >= lo, field, value, "be >= " + config_value_text(lo));
}

ConfigCheck& ConfigCheck::in_range(std::string_view field, double value, double lo, double hi) {
  return require(value >= lo && value <= hi, field, value,
                 "be in [" + config_value_text(lo) + ", " + config_value_text(hi) + "]");
}

ConfigCheck& ConfigCheck::at_least(std::string_view field, long long value, long long lo) {
  if (!(value >= lo)) fail(field, std::to_string(value), "be >= " + std::to_string(lo));
  return *this;
}

ConfigCheck& ConfigCheck::not_above(std::string_view field, double value,
                                    std::string_view other_field, double other) {
  return require(
      value <= other, field, value,
      "be <= " + part_ + "." + std::string(other_field) + " (" + config_value_text(other) + ")");
}

ConfigCheck& ConfigCheck::below(std::string_view field, double value, std::string_view other_field,
                                double other) {
  return require(
      value < other, field, value,
      "be < " + part_ + "." + std::string(other_field) + " (" + config_value_text(other) + ")");
}

}  // namespace flocke
