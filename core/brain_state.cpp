// BrainState codec. Every persisted field is listed once, in a visit_* function that the
// writer and the reader share, so saving and loading cannot drift apart.
#include "core/brain_state.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

namespace flocke {
namespace {

// Appends named tensors to a BrainState.
class TensorWriter {
 public:
  static constexpr bool kReads = false;
  explicit TensorWriter(proto::BrainState& out) : out_(out) {}

  template <typename T>
  void operator()(const std::string& name, const T& value) {
    proto::Tensor& t = *out_.add_tensors();
    t.set_name(name);
    write(t, value);
  }
  // A tensor that states saved before it existed lack: written like any other.
  template <typename T>
  void optional(const std::string& name, const T& value) {
    (*this)(name, value);
  }
  // A tensor older states hold and nothing reads any more: never written.
  void retired(const std::string&) {}

 private:
  static void write(proto::Tensor& t, float v) { t.add_floats(v); }
  static void write(proto::Tensor& t, bool v) { t.add_ints(v ? 1 : 0); }
  static void write(proto::Tensor& t, std::int32_t v) { t.add_ints(v); }
  static void write(proto::Tensor& t, std::uint64_t v) { t.add_words(v); }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static void write(proto::Tensor& t, E v) {
    t.add_ints(static_cast<std::int64_t>(v));
  }
  static void write(proto::Tensor& t, const Eigen::ArrayXf& v) {
    t.mutable_floats()->Add(v.data(), v.data() + v.size());
  }
  static void write(proto::Tensor& t, const std::vector<float>& v) {
    t.mutable_floats()->Add(v.begin(), v.end());
  }
  static void write(proto::Tensor& t, const std::vector<std::uint32_t>& v) {
    for (auto x : v) t.add_ints(x);
  }
  template <std::size_t N>
  static void write(proto::Tensor& t, const std::array<float, N>& v) {
    t.mutable_floats()->Add(v.begin(), v.end());
  }
  template <std::size_t N>
  static void write(proto::Tensor& t, const std::array<std::int32_t, N>& v) {
    for (auto x : v) t.add_ints(x);
  }
  template <std::size_t N>
  static void write(proto::Tensor& t, const std::array<std::uint64_t, N>& v) {
    for (auto x : v) t.add_words(x);
  }

  proto::BrainState& out_;
};

// Reads named tensors back, checking presence, kind and size.
class TensorReader {
 public:
  static constexpr bool kReads = true;
  explicit TensorReader(const proto::BrainState& in) : in_(in) {
    for (const auto& t : in.tensors()) {
      if (!by_name_.emplace(t.name(), &t).second)
        throw Error(ErrorKind::kInvalidArgument, "brain state has tensor '" + t.name() + "' twice");
    }
  }

  template <typename T>
  void operator()(const std::string& name, T& value) {
    const auto it = by_name_.find(name);
    if (it == by_name_.end()) throw Error(ErrorKind::kInvalidArgument, "brain state has no tensor '" + name + "'");
    read(*it->second, value);
    named_.insert(it->first);
  }
  // A tensor that states saved before it existed lack: read if present, else the value
  // keeps its fresh default.
  template <typename T>
  void optional(const std::string& name, T& value) {
    if (const auto it = by_name_.find(name); it != by_name_.end()) {
      read(*it->second, value);
      named_.insert(it->first);
    }
  }
  // A tensor older states hold and nothing reads any more: accepted and ignored.
  void retired(const std::string& name) {
    if (const auto it = by_name_.find(name); it != by_name_.end()) named_.insert(it->first);
  }

  // Once every visit is done: a tensor the layout does not name (a typo, another build's
  // state, padding) is refused rather than stored and carried along unseen.
  void require_every_tensor_named(const std::string& preset) const {
    if (named_.size() == by_name_.size()) return;
    for (const auto& t : in_.tensors()) {
      if (!named_.count(t.name())) {
        throw Error(ErrorKind::kInvalidArgument, "brain state has " + std::to_string(by_name_.size() - named_.size()) +
                              " tensors the '" + preset + "' layout does not name, the first '" +
                              t.name() + "'");
      }
    }
  }

 private:
  static void expect_size(const proto::Tensor& t, std::size_t got, std::size_t want) {
    if (got != want) {
      throw Error(ErrorKind::kInvalidArgument, "brain state tensor '" + t.name() + "' has " + std::to_string(got) +
                            " values, expected " + std::to_string(want));
    }
  }
  // Every float of a brain is finite; a NaN or infinity would reach the servos.
  static void expect_finite(const proto::Tensor& t) {
    for (float x : t.floats()) {
      if (!std::isfinite(x))
        throw Error(ErrorKind::kInvalidArgument, "brain state tensor '" + t.name() + "' holds a non-finite value");
    }
  }
  static std::int32_t to_int32(const proto::Tensor& t, std::int64_t x) {
    if (x < INT32_MIN || x > INT32_MAX)
      throw Error(ErrorKind::kInvalidArgument, "brain state tensor '" + t.name() + "' holds an integer out of range");
    return static_cast<std::int32_t>(x);
  }
  static void read(const proto::Tensor& t, float& v) {
    expect_size(t, t.floats_size(), 1);
    expect_finite(t);
    v = t.floats(0);
  }
  static void read(const proto::Tensor& t, bool& v) {
    expect_size(t, t.ints_size(), 1);
    v = t.ints(0) != 0;
  }
  static void read(const proto::Tensor& t, std::int32_t& v) {
    expect_size(t, t.ints_size(), 1);
    v = to_int32(t, t.ints(0));
  }
  static void read(const proto::Tensor& t, std::uint64_t& v) {
    expect_size(t, t.words_size(), 1);
    v = t.words(0);
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static void read(const proto::Tensor& t, E& v) {
    expect_size(t, t.ints_size(), 1);
    v = static_cast<E>(to_int32(t, t.ints(0)));  // the range of each enum is checked afterwards
  }
  // Fixed-size state: the restored size must equal the one this brain was built with.
  static void read(const proto::Tensor& t, Eigen::ArrayXf& v) {
    expect_size(t, t.floats_size(), static_cast<std::size_t>(v.size()));
    expect_finite(t);
    std::copy(t.floats().begin(), t.floats().end(), v.data());
  }
  template <std::size_t N>
  static void read(const proto::Tensor& t, std::array<float, N>& v) {
    expect_size(t, t.floats_size(), N);
    expect_finite(t);
    std::copy(t.floats().begin(), t.floats().end(), v.begin());
  }
  template <std::size_t N>
  static void read(const proto::Tensor& t, std::array<std::int32_t, N>& v) {
    expect_size(t, t.ints_size(), N);
    for (std::size_t i = 0; i < N; ++i) v[i] = to_int32(t, t.ints(static_cast<int>(i)));
  }
  template <std::size_t N>
  static void read(const proto::Tensor& t, std::array<std::uint64_t, N>& v) {
    expect_size(t, t.words_size(), N);
    std::copy(t.words().begin(), t.words().end(), v.begin());
  }
  // Structure-sized state (synapse lists): takes the saved size; validated afterwards.
  static void read(const proto::Tensor& t, std::vector<float>& v) {
    expect_finite(t);
    v.assign(t.floats().begin(), t.floats().end());
  }
  static void read(const proto::Tensor& t, std::vector<std::uint32_t>& v) {
    v.resize(static_cast<std::size_t>(t.ints_size()));
    for (int i = 0; i < t.ints_size(); ++i) {
      if (t.ints(i) < 0 || t.ints(i) > 0xFFFFFFFFll)
        throw Error(ErrorKind::kInvalidArgument, "brain state tensor '" + t.name() + "' has an index out of range");
      v[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(t.ints(i));
    }
  }

  const proto::BrainState& in_;
  // Views of the names in `in_`, which outlives the reader.
  std::unordered_map<std::string_view, const proto::Tensor*> by_name_;
  std::unordered_set<std::string_view> named_;
};

// Synapse structure and signs: read before the network exists.
template <typename V, typename T>
void visit_topology(V& v, T& t) {
  v("topology.sign", t.sign);
  v("topology.row_begin", t.synapses.row_begin);
  v("topology.post", t.synapses.post);
  v("topology.weight", t.synapses.weight);
}

template <typename V, typename S>
void visit_network(V& v, S& s) {
  v("snn.v", s.v);
  v("snn.u", s.u);
  v("snn.trace", s.trace);
  v("snn.refractory", s.refractory);
  v("snn.spiked", s.spiked);
  v("snn.eligibility", s.eligibility);
  v("snn.substep_count", s.substep_count);
}

template <typename V, typename S>
void visit_cerebellum(V& v, S& s) {
  v("cerebellum.granule_rate", s.granule_rate);
  v("cerebellum.golgi_bias", s.golgi_bias);
  v("cerebellum.active_fraction", s.active_fraction);
  v("cerebellum.granule_threshold", s.granule_threshold);
  v("cerebellum.synapse_begin", s.synapse_begin);
  v("cerebellum.synapse_granule", s.synapse_granule);
  v("cerebellum.pf_weight", s.weight);
  v("cerebellum.pf_eligibility", s.eligibility);
  v("cerebellum.apical_input", s.apical_input);
  v("cerebellum.v_apical", s.v_apical);
  v("cerebellum.v_basal", s.v_basal);
  v("cerebellum.calcium", s.calcium);
  v("cerebellum.v_soma", s.v_soma);
  v("cerebellum.refractory", s.refractory);
  v("cerebellum.simple_spike", s.simple_spike);
  v("cerebellum.activity", s.activity);
  v("cerebellum.inhibition", s.inhibition);
  v("cerebellum.rebound", s.rebound);
  v("cerebellum.dcn", s.dcn);
  v("cerebellum.ltd", s.ltd);
  v("cerebellum.ltp", s.ltp);
  v("cerebellum.correction", s.correction);
  v("cerebellum.mean_abs_correction", s.mean_abs_correction);
  v("cerebellum.step", s.step);
}

template <typename V, typename S>
void visit_olive(V& v, S& s) {
  v("olive.climbing_fibre", s.climbing_fibre);
  v("olive.forward_gain", s.forward_gain);
  v("olive.previous_joint_angle", s.previous_joint_angle);
  v("olive.forward_error_mean", s.forward_error_mean);
  v("olive.previous_angular_velocity", s.previous_angular_velocity);
  v("olive.angular_acceleration_ema", s.angular_acceleration_ema);
  v("olive.vestibular_error", s.vestibular_error);
  v("olive.previous_yaw", s.previous_yaw);
  v("olive.heading_gain", s.heading_gain);
  v("olive.navigation_error", s.navigation_error);
  v("olive.vor_modulation", s.vor_modulation);
  v("olive.obstacle_cf", s.obstacle_cf);
  v("olive.primed", s.primed);
}

template <typename V, typename S>
void visit_gate(V& v, S& s) {
  v("gate.competence", s.competence);
  v("gate.stable_streak", s.stable_streak);
  v.optional("gate.velocity_ema_m_s", s.velocity_ema_m_s);
  v.optional("gate.actor_skill", s.actor_skill);
}

template <typename V, typename S>
void visit_neuromodulators(V& v, S& s) {
  v("neuromodulators.dopamine", s.dopamine);
  v("neuromodulators.serotonin", s.serotonin);
  v("neuromodulators.norepinephrine", s.norepinephrine);
  v("neuromodulators.acetylcholine", s.acetylcholine);
  v("neuromodulators.valence", s.valence);
  v("neuromodulators.arousal", s.arousal);
}

template <typename V, typename S>
void visit_decoder(V& v, S& s) {
  // Optional: a brain saved before the learnt readout had a rate-deviation decoder, whose
  // tensors (decoder.*) are ignored; its readout starts fresh and learns again.
  v.retired("decoder.rate");
  v.retired("decoder.baseline");
  v.optional("readout.rate", s.rate);
  v.optional("readout.mean_rate", s.mean_rate);
  v.optional("readout.weight", s.weight);
  v.optional("readout.bias", s.bias);
  // Reward learning came later still: a brain without it starts V from 0.
  v.optional("readout.reward_weight", s.reward_weight);
  v.optional("readout.eligibility", s.eligibility);
  v.optional("readout.exploration", s.exploration);
  v.optional("readout.gait_reward_baseline", s.gait_reward_baseline);
  v.optional("readout.gait_reward_primed", s.gait_reward_primed);
}

template <typename V, typename S>
void visit_posture(V& v, S& s) {
  v("posture.posture", s.posture);
  v("posture.steps_in_posture", s.steps_in_posture);
  v("posture.total_steps", s.total_steps);
  v("posture.kick_phase_rad", s.kick_phase_rad);
  v("posture.roll_direction", s.roll_direction);
}

template <typename V, typename S>
void visit_avoidance(V& v, S& s) {
  v("avoidance.weight", s.weight);
  v("avoidance.eligibility", s.eligibility);
  v("avoidance.response", s.response);
}

template <typename V, typename S>
void visit_steering(V& v, S& vor, auto& pid, auto& memory, auto& tumble) {
  v("vor.smoothed_steer", vor.smoothed_steer);
  v("vor.previous_heading", vor.previous_heading);
  v("vor.has_previous", vor.has_previous);
  v("phototaxis.integral", pid.integral);
  v("phototaxis.previous_error", pid.previous_error);
  v("phototaxis.has_previous", pid.has_previous);
  v("phototaxis.smoothed_steer", pid.smoothed_steer);
  v("light_memory.has_direction", memory.has_direction);
  v("light_memory.remembering", memory.remembering);
  v("light_memory.target_yaw_rad", memory.target_yaw_rad);
  v("light_memory.remaining_s", memory.remaining_s);
  v("tumble.phase", tumble.phase);
  v("tumble.steps_in_phase", tumble.steps_in_phase);
  v("tumble.run_length", tumble.run_length);
  v("tumble.run_start_brightness", tumble.run_start_brightness);
  v("tumble.sniff_brightness_sum", tumble.sniff_brightness_sum);
  v("tumble.sniff_offset_sum", tumble.sniff_offset_sum);
  v("tumble.tumble_count", tumble.tumble_count);
}

template <typename V, typename S>
void visit_loop(V& v, S& s, auto& reward, auto& task) {
  v("loop.previous_command", s.previous_command.u);
  v("loop.previous_steer", s.previous_steer);
  v("loop.previous_task_error", s.previous_task_error);
  v("loop.reward_baseline", s.reward_baseline);
  v("loop.reward_baseline_primed", s.reward_baseline_primed);
  v("reward.previous_upright", reward.previous_upright);
  v("task_error.previous_distance_m", task.previous_distance_m);
}

// All three pattern generators are saved, so a brain may change CPG between sessions.
template <typename V, typename B>
void visit_cpgs(V& v, B& brain) {
  auto& spinal = brain.spinal_cpg().mutable_state();
  v("spinal_cpg.phase_rad", spinal.phase_rad);
  v("spinal_cpg.maturation_step", spinal.maturation_step);
  v("freenove_cpg.phase_rad", brain.freenove_cpg().mutable_state().phase_rad);
  auto& mogli = brain.mogli_cpg().mutable_state();
  v("mogli.membrane_mv", mogli.membrane_mv);
  v("mogli.recovery", mogli.recovery);
  v("mogli.synapse_drive", mogli.synapse_drive);
  v("mogli.synapse", mogli.synapse);
  v("mogli.adaptation", mogli.adaptation);
  v("mogli.rate", mogli.rate);
  v("mogli.output_ema", mogli.output_ema);
  v("mogli.hip_integral", mogli.hip_integral);
  v("mogli.coupling", mogli.coupling);
  v("mogli.eligibility", mogli.eligibility);
  v("mogli.substep_carry_ms", mogli.substep_carry_ms);
  v("mogli.maturation_step", mogli.maturation_step);
  v("mogli.phase_rad", mogli.phase_rad);
  v("mogli.half_period_s", mogli.half_period_s);
  v("mogli.time_in_half_s", mogli.time_in_half_s);
  v("mogli.fl_hip_flexing", mogli.fl_hip_flexing);
}

// Everything but the topology, in one place for both directions.
template <typename V, typename B>
void visit_brain(V& v, B& brain) {
  visit_network(v, brain.network().mutable_state());
  visit_cerebellum(v, brain.cerebellum().mutable_state());
  visit_olive(v, brain.olive().mutable_state());
  visit_gate(v, brain.gate().mutable_state());
  visit_neuromodulators(v, brain.neuromodulators().mutable_state());
  visit_decoder(v, brain.decoder().mutable_state());
  visit_posture(v, brain.posture().mutable_state());
  visit_avoidance(v, brain.avoidance().mutable_state());
  visit_steering(v, brain.vor().mutable_state(), brain.phototaxis().mutable_state(),
                 brain.light_memory().mutable_state(), brain.run_and_tumble().mutable_state());
  visit_loop(v, brain.loop_state(), brain.reward_function().mutable_state(),
             brain.task_error().mutable_state());
  visit_cpgs(v, brain);
  v.optional("sensors.last_finite", brain.sensor_guard().mutable_state().last_finite);
  Random::State random_state = brain.random().state();
  v("random.state", random_state);
  if constexpr (V::kReads) brain.random().set_state(random_state);
}

void check_topology(const Topology& t) {
  const auto n = static_cast<std::size_t>(t.neuron_count);
  const auto& rows = t.synapses;
  if (t.sign.size() != n) {
    throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.sign' has " +
                          std::to_string(t.sign.size()) + " values for " + std::to_string(n) +
                          " neurons");
  }
  if (rows.row_begin.size() != n + 1 || rows.row_begin.front() != 0 ||
      rows.row_begin.back() != rows.post.size()) {
    throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.row_begin' does not fit 'topology.post'");
  }
  if (rows.weight.size() != rows.post.size()) {
    throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.weight' has " +
                          std::to_string(rows.weight.size()) + " values for " +
                          std::to_string(rows.post.size()) + " synapses");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (rows.row_begin[i + 1] < rows.row_begin[i]) {
      throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.row_begin' is not ordered");
    }
    if (t.sign[i] != 1.0f && t.sign[i] != -1.0f) {
      throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.sign' holds a value other than +-1");
    }
  }
  for (std::size_t s = 0; s < rows.post.size(); ++s) {
    if (rows.post[s] >= n) {
      throw Error(ErrorKind::kInvalidArgument, "brain state tensor 'topology.post' names a neuron outside the network");
    }
  }
}

void expect_range(bool ok, const char* what) {
  if (!ok) throw Error(ErrorKind::kInvalidArgument, std::string("brain state '") + what + "' is out of range");
}

bool all_binary(const Eigen::ArrayXf& x) { return ((x == 0.0f) || (x == 1.0f)).all(); }

// Values the field readers cannot judge alone: enums, counters, flags and levels that the
// step relies on staying in range (a crafted file must not overflow or invert a gait).
void check_ranges(Brain& brain) {
  const auto& snn = brain.network().state();
  expect_range(all_binary(snn.spiked), "snn.spiked");
  expect_range((snn.refractory >= 0.0f).all() && (snn.refractory <= 1.0f).all(), "snn.refractory");
  expect_range((snn.trace >= 0.0f).all(), "snn.trace");
  const auto& gate = brain.gate().state();
  expect_range(gate.competence >= 0.0f && gate.competence <= 1.0f, "gate.competence");
  expect_range(gate.stable_streak >= 0 && gate.stable_streak <= brain.config().gate.ramp_steps,
               "gate.stable_streak");
  expect_range(gate.actor_skill >= 0.0f && gate.actor_skill <= 1.0f, "gate.actor_skill");
  // The readout never learns past its limit; a crafted 1e38 would overflow to inf - inf.
  const auto& readout = brain.decoder().state();
  const float limit = brain.config().decoder.weight_limit;
  expect_range(readout.weight.abs().maxCoeff() <= limit, "readout.weight");
  expect_range(readout.reward_weight.abs().maxCoeff() <= limit, "readout.reward_weight");
  // The noise stays within a few of its sd (10 sd: never reached in a run), and so does
  // its eligibility (activity in [-1, 1] times the noise); a crafted larger one would
  // hold the actor at an offset.
  const float noise_limit = 10.0f * brain.config().decoder.exploration_sd;
  expect_range(std::all_of(readout.exploration.begin(), readout.exploration.end(),
                           [noise_limit](float x) { return std::abs(x) <= noise_limit; }),
               "readout.exploration");
  expect_range(readout.eligibility.abs().maxCoeff() <= noise_limit, "readout.eligibility");
  expect_range(readout.gait_reward_primed == 0 || readout.gait_reward_primed == 1,
               "readout.gait_reward_primed");
  // The gait's reward is a speed clamped to +-5 m/s plus the upright term.
  expect_range(std::abs(readout.gait_reward_baseline) <=
                   kMaxGaitSpeedM_s + brain.config().decoder.upright_weight,
               "readout.gait_reward_baseline");
  expect_range(std::all_of(readout.bias.begin(), readout.bias.end(),
                           [limit](float b) { return std::abs(b) <= limit; }),
               "readout.bias");
  // Spikes per substep: a rate is in [0, 1].
  expect_range((readout.rate >= 0.0f).all() && (readout.rate <= 1.0f).all(), "readout.rate");
  expect_range((readout.mean_rate >= 0.0f).all() && (readout.mean_rate <= 1.0f).all(),
               "readout.mean_rate");
  expect_range(std::abs(gate.velocity_ema_m_s) <= brain.config().gate.max_speed_m_s,
               "gate.velocity_ema_m_s");
  const auto& mod = brain.neuromodulators().state();
  for (float level : {mod.dopamine, mod.serotonin, mod.norepinephrine, mod.acetylcholine}) {
    expect_range(level >= 0.0f && level <= 1.0f, "neuromodulators");
  }
  const auto& posture = brain.posture().mutable_state();
  expect_range(static_cast<int>(posture.posture) >= 0 &&
                   static_cast<int>(posture.posture) <= static_cast<int>(Posture::kDestabilized),
               "posture.posture");
  expect_range(posture.steps_in_posture >= 0 && posture.total_steps >= 0, "posture steps");
  for (float w : brain.avoidance().state().weight)
    expect_range(w >= 0.0f && w <= 1.0f, "avoidance.weight");
  for (float e : brain.avoidance().state().eligibility)
    expect_range(e >= 0.0f && e <= 1.0f, "avoidance.eligibility");
  const auto& tumble = brain.run_and_tumble().mutable_state();
  expect_range(static_cast<int>(tumble.phase) >= 0 &&
                   static_cast<int>(tumble.phase) <= static_cast<int>(TumblePhase::kTumble),
               "tumble.phase");
  const auto& tumble_config = brain.config().run_and_tumble;
  const int longest_phase = std::max(
      {tumble_config.max_run_steps, tumble_config.sniff_steps, tumble_config.tumble_steps});
  expect_range(tumble.steps_in_phase >= 0 && tumble.steps_in_phase <= longest_phase,
               "tumble.steps_in_phase");
  expect_range(tumble.run_length >= 1 && tumble.run_length <= tumble_config.max_run_steps,
               "tumble.run_length");
  expect_range(tumble.tumble_count >= 0, "tumble.tumble_count");
  expect_range(brain.light_memory().mutable_state().remaining_s >= 0.0f,
               "light_memory.remaining_s");
  expect_range(brain.spinal_cpg().mutable_state().maturation_step >= 0,
               "spinal_cpg.maturation_step");
  const auto& mogli = brain.mogli_cpg().mutable_state();
  expect_range(mogli.maturation_step >= 0, "mogli.maturation_step");
  expect_range(mogli.substep_carry_ms >= 0.0f && mogli.substep_carry_ms < 1000.0f,
               "mogli.substep_carry_ms");
  expect_range(
      mogli.half_period_s > 0.0f && mogli.half_period_s < 100.0f && mogli.time_in_half_s >= 0.0f,
      "mogli half period");
  expect_range(mogli.fl_hip_flexing == 0 || mogli.fl_hip_flexing == 1, "mogli.fl_hip_flexing");
  expect_range(brain.olive().state().primed == 0 || brain.olive().state().primed == 1,
               "olive.primed");
  const float last_dt_s = brain.sensor_guard().last_control_period_s();
  expect_range(last_dt_s > 0.0f && last_dt_s <= 1.0f, "sensors.last_finite");
  expect_range(brain.loop_state().reward_baseline_primed == 0 ||
                   brain.loop_state().reward_baseline_primed == 1,
               "loop.reward_baseline_primed");
}

}  // namespace

proto::BrainState save_brain_state(const Brain& const_brain) {
  // One field list serves both directions; the writer only reads through it, and the
  // only write in the list is guarded by V::kReads.
  Brain& brain = const_cast<Brain&>(const_brain);
  proto::BrainState out;
  out.set_format_version(kBrainStateFormatVersion);
  const Topology& t = brain.network().topology();
  out.set_topology_preset(t.preset.name);
  out.set_topology_fingerprint(t.fingerprint);
  out.set_neuron_count(static_cast<std::uint32_t>(t.neuron_count));
  out.set_seed(brain.config().seed);
  out.set_cpg(std::string(cpg_kind_name(brain.config().cpg)));
  auto* counters = out.mutable_counters();
  counters->set_session_count(brain.counters().session_count);
  counters->set_total_steps(brain.counters().total_steps);
  counters->set_session_steps(brain.counters().session_steps);
  auto* summary = out.mutable_summary();
  summary->set_competence(brain.gate().competence());
  summary->set_cpg_weight(brain.gate().cpg_weight());
  summary->set_dopamine(brain.neuromodulators().state().dopamine);
  summary->set_mean_firing_fraction(brain.network_firing_fraction());
  summary->set_plastic_synapses(
      static_cast<std::uint32_t>(brain.network().plastic_synapses().size()));
  summary->set_synapses(static_cast<std::uint32_t>(t.synapses.size()));

  TensorWriter writer(out);
  visit_topology(writer, t);
  visit_brain(writer, brain);
  return out;
}

Brain restore_brain(const proto::BrainState& state, BrainConfig config) {
  if (state.format_version() != kBrainStateFormatVersion) {
    throw Error(ErrorKind::kSchema, "brain state format " + std::to_string(state.format_version()) +
                              " is not supported (this build reads format " +
                              std::to_string(kBrainStateFormatVersion) + ")");
  }
  TopologyPreset preset;
  try {
    preset = preset_by_name(state.topology_preset());
  } catch (const Error& e) {
    throw Error(ErrorKind::kInvalidArgument, std::string("brain state: ") + e.what());
  }
  std::uint64_t wanted_fingerprint = 0;
  try {
    wanted_fingerprint = topology_fingerprint(preset_by_name(config.preset));
  } catch (const Error& e) {
    throw Error(ErrorKind::kInvalidArgument, std::string("brain configuration: ") + e.what());
  }
  if (config.preset != state.topology_preset() ||
      state.topology_fingerprint() != topology_fingerprint(preset)) {
    throw Error(ErrorKind::kInvalidArgument, "brain topology mismatch: the brain is '" + state.topology_preset() +
                          "' (fingerprint " + fingerprint_hex(state.topology_fingerprint()) +
                          "), expected '" + config.preset + "' (fingerprint " +
                          fingerprint_hex(wanted_fingerprint) + ")");
  }
  try {
    config.cpg = cpg_kind_from_name(state.cpg());
  } catch (const Error& e) {
    throw Error(ErrorKind::kInvalidArgument, std::string("brain state: ") + e.what());
  }
  config.seed = state.seed();

  TensorReader reader(state);
  Topology topology = layout_topology(preset);
  if (state.neuron_count() != static_cast<std::uint32_t>(topology.neuron_count)) {
    throw Error(ErrorKind::kInvalidArgument, "brain state has " + std::to_string(state.neuron_count()) +
                          " neurons, preset '" + preset.name + "' has " +
                          std::to_string(topology.neuron_count));
  }
  visit_topology(reader, topology);
  check_topology(topology);

  Brain brain(config, std::move(topology), Random(config.seed));
  visit_brain(reader, brain);
  reader.require_every_tensor_named(preset.name);
  if (const auto misfit = brain.cerebellum().state_misfit(brain.cerebellum().state());
      !misfit.empty()) {
    throw Error(ErrorKind::kInvalidArgument, "brain state " + std::string(misfit) + " (the '" + preset.name +
                          "' topology)");
  }
  check_ranges(brain);
  brain.network().state_restored();
  auto& counters = brain.mutable_counters();
  counters.session_count = state.counters().session_count();
  counters.total_steps = state.counters().total_steps();
  counters.session_steps = state.counters().session_steps();
  return brain;
}

void check_brain_state(const proto::BrainState& state) {
  BrainConfig config;
  config.preset = state.topology_preset();
  restore_brain(state, config);
}

std::size_t brain_state_bytes(const Brain& brain) { return save_brain_state(brain).ByteSizeLong(); }

}  // namespace flocke
