// Checks of a configuration's fields where the configuration is declared, as NEST's neuron
// models check their parameters: each part's Config::validate() is a list of one-line rules.
// A failing rule throws Error(kInvalidArgument) naming the part, the field, its value and
// the allowed range ("cerebellum.tau_apical = 0: must be >= 1"), at the first field that
// fails. NaN fails every check. Infinity passes the one-sided ones (positive, non_negative,
// not_below): a threshold or limit of +inf means "never" or "unbounded", which is how an
// ablation switches a threshold off; gains, which multiply, are finite_non_negative, since
// inf x 0 is NaN.
#pragma once

#include <string>
#include <string_view>

namespace flocke {

class ConfigCheck {
 public:
  // `part` as BrainConfig names it ("cerebellum", "freenove_cpg.ik").
  explicit ConfigCheck(std::string_view part) : part_(part) {}

  ConfigCheck& finite(std::string_view field, double value);                // signed gains
  ConfigCheck& positive(std::string_view field, double value);              // > 0
  ConfigCheck& non_negative(std::string_view field, double value);          // >= 0
  ConfigCheck& finite_non_negative(std::string_view field, double value);   // gains: >= 0, finite
  ConfigCheck& not_below(std::string_view field, double value, double lo);  // >= lo
  ConfigCheck& in_range(std::string_view field, double value, double lo, double hi);  // [lo, hi]
  ConfigCheck& at_least(std::string_view field, long long value, long long lo);       // integers
  // Two fields in order: value <= other (not_above) or value < other (below).
  ConfigCheck& not_above(std::string_view field, double value, std::string_view other_field,
                         double other);
  ConfigCheck& below(std::string_view field, double value, std::string_view other_field,
                     double other);
  // Any other rule: fails with "<part>.<field> = <value>: must <rule>" unless `ok` (write
  // the condition so that NaN makes it false).
  ConfigCheck& require(bool ok, std::string_view field, double value, std::string_view rule);

  const std::string& part() const { return part_; }

 private:
  [[noreturn]] void fail(std::string_view field, std::string_view value,
                         std::string_view rule) const;

  std::string part_;
};

// A value as a check prints it: a whole number as an integer (600000, not 6e+05), else the
// shortest text that reads back as the same float (or, for a value no float holds, the
// same double): 0 -> "0", 0.5 -> "0.5", 0.1f -> "0.1".
std::string config_value_text(double value);

}  // namespace flocke
