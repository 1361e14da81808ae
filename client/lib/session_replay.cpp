// Session replay.
#include "client/lib/session_replay.h"

#include <google/protobuf/util/field_comparator.h>
#include <google/protobuf/util/message_differencer.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <charconv>
#include <cstring>
#include <initializer_list>
#include <string_view>
#include <unordered_map>

#include "core/brain_state.h"
#include "core/telemetry_frame.h"
#include "proto/error.h"

namespace flocke::client {
namespace {

// Shortest text that reads back as the same float, so two values that differ in the last
// bit never print alike.
std::string value_text(float value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}
std::string value_text(std::int64_t value) { return std::to_string(value); }
std::string value_text(std::uint64_t value) { return std::to_string(value); }

bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

// "" if the two value lists are equal bitwise, else what differs first.
template <typename T>
std::string values_difference(const std::string& tensor, const char* kind,
                              const google::protobuf::RepeatedField<T>& a,
                              const google::protobuf::RepeatedField<T>& b) {
  if (a.size() != b.size()) {
    return "tensor '" + tensor + "' has " + std::to_string(a.size()) + " " + kind + " vs " +
           std::to_string(b.size());
  }
  if (a.empty() || std::memcmp(a.data(), b.data(), sizeof(T) * a.size()) == 0) return "";
  for (int i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) {
      return "tensor '" + tensor + "': " + kind + " " + std::to_string(i) + " is " +
             value_text(a[i]) + " vs " + value_text(b[i]);
    }
  }
  return "";
}

std::string tensor_difference(const proto::Tensor& a, const proto::Tensor& b) {
  std::string d = values_difference(a.name(), "floats", a.floats(), b.floats());
  if (d.empty()) d = values_difference(a.name(), "ints", a.ints(), b.ints());
  if (d.empty()) d = values_difference(a.name(), "words", a.words(), b.words());
  return d;
}

// The first difference among the typed fields but `ignored`, as MessageDifferencer says it
// ("counters.total_steps: 600 -> 601"); "" if none.
std::string fields_difference(const proto::BrainState& a, const proto::BrainState& b,
                              std::initializer_list<const char*> ignored) {
  std::string report;
  {
    google::protobuf::util::DefaultFieldComparator nan_is_nan;  // as the commands compare
    nan_is_nan.set_treat_nan_as_equal(true);
    google::protobuf::util::MessageDifferencer differ;
    differ.set_field_comparator(&nan_is_nan);
    for (const char* name : ignored)
      differ.IgnoreField(proto::BrainState::descriptor()->FindFieldByName(name));
    differ.ReportDifferencesToString(&report);
    if (differ.Compare(a, b)) return "";
  }  // the report is complete once the differencer is gone
  if (report.empty()) return "the states' fields differ";
  std::string first = report.substr(0, report.find('\n'));
  constexpr std::string_view kModified = "modified: ";  // "added:", "deleted:" say more
  if (first.starts_with(kModified)) first.erase(0, kModified.size());
  return first;
}

}  // namespace

SessionStart session_start(const proto::Session& session, const proto::Brain& brain) {
  auto summary = nlohmann::json::parse(session.summary_json(), nullptr, false);
  if (!summary.is_object()) summary = nlohmann::json::object();
  const auto text = [&summary](const char* key, const std::string& otherwise) {
    const auto at = summary.find(key);
    return at != summary.end() && at->is_string() ? at->get<std::string>() : otherwise;
  };
  SessionStart start;
  start.spec.body = text("body", brain.body());
  start.start_version = session.start_version();
  if (!start.start_version.empty()) return start;  // the preset comes with the state
  const std::string what = "session " + std::to_string(session.id());
  if (text("start", "") != "fresh") {
    throw Error(ErrorKind::kInvalidArgument,
                what +
                    " has no start version and its summary does not say it began fresh "
                    "(\"start\": \"fresh\"): the brain it started from is unknown");
  }
  const auto seed = summary.find("fresh_seed");
  if (seed == summary.end() || !seed->is_number_unsigned()) {
    throw Error(ErrorKind::kInvalidArgument,
                what +
                    " began fresh but its summary has no \"fresh_seed\": its brain cannot "
                    "be rebuilt");
  }
  start.spec.fresh_seed = seed->get<std::uint64_t>();
  start.spec.preset = text("preset", brain.preset());
  start.spec.cpg = cpg_kind_from_name(text("cpg", "sine"));
  return start;
}

SessionReplayer::SessionReplayer(Brain& brain) : brain_(brain) { brain_.begin_session(); }

void SessionReplayer::step(const proto::Frame& frame) {
  if (finished_) throw Error(ErrorKind::kInvalidArgument, "a replay takes no frames once finished");
  if (frame.sequence() != report_.steps) {
    throw Error(ErrorKind::kInvalidArgument,
                "frame " + std::to_string(frame.sequence()) + " came where frame " +
                    std::to_string(report_.steps) + " was due: " +
                    (frame.sequence() > report_.steps ? "frames are missing" : "out of order") +
                    ", so the session cannot be replayed");
  }
  if (frame.joint_velocity_rad_s().empty()) {
    throw Error(ErrorKind::kInvalidArgument,
                "frame " + std::to_string(frame.sequence()) +
                    " has no joint velocities: it was recorded before frames carried every "
                    "input of the brain's step, so it cannot be replayed");
  }
  // Both read before the step, so a damaged frame changes nothing.
  const Sensors sensors = sensors_from_frame(frame);
  const MotorCommand recorded = command_from_frame(frame);
  brain_.step(sensors, command_);
  if (!report_.first_difference) {
    for (int j = 0; j < kMotorCount; ++j) {
      if (!same_bits(recorded.u[j], command_.u[j])) {
        report_.first_difference =
            ReplayDifference{frame.sequence(), j, recorded.u[j], command_.u[j]};
        break;
      }
    }
  }
  if (frame.episode_reset()) brain_.reset_episode();
  ++report_.steps;
}

ReplayReport SessionReplayer::finish(const proto::BrainState* end_state) {
  if (finished_) throw Error(ErrorKind::kInvalidArgument, "a replay finishes once");
  finished_ = true;
  brain_.end_session();
  if (end_state != nullptr) {
    report_.end_state_difference = brain_state_difference(save_brain_state(brain_), *end_state);
    report_.end_state_matches = report_.end_state_difference.empty();
  }
  return report_;
}

ReplayReport replay_frames(Brain& brain, const std::vector<proto::Frame>& frames,
                           const proto::BrainState* end_state) {
  SessionReplayer replayer(brain);
  for (const proto::Frame& frame : frames) replayer.step(frame);
  return replayer.finish(end_state);
}

std::string brain_state_difference(const proto::BrainState& a, const proto::BrainState& b) {
  // What the state is and its counters first; the summary last, as it derives from tensors.
  if (std::string d = fields_difference(a, b, {"tensors", "summary"}); !d.empty()) return d;
  std::unordered_map<std::string_view, const proto::Tensor*> in_b;
  in_b.reserve(static_cast<std::size_t>(b.tensors_size()));
  for (const proto::Tensor& t : b.tensors()) in_b.emplace(t.name(), &t);
  for (const proto::Tensor& t : a.tensors()) {
    const auto other = in_b.find(t.name());
    if (other == in_b.end()) return "tensor '" + t.name() + "' is only in the first state";
    if (std::string d = tensor_difference(t, *other->second); !d.empty()) return d;
    in_b.erase(other);
  }
  for (const proto::Tensor& t : b.tensors()) {
    if (in_b.count(t.name()) != 0) return "tensor '" + t.name() + "' is only in the second state";
  }
  return fields_difference(a, b, {"tensors"});
}

}  // namespace flocke::client
