// MogliCpg: 24-neuron Izhikevich half-centre oscillator with learnable leg coupling.
#include "core/mogli_cpg.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {

constexpr float kPi = 3.14159265f;

constexpr int flexor(int joint) { return 2 * joint; }
constexpr int extensor(int joint) { return 2 * joint + 1; }

int contralateral(int leg) {
  constexpr std::array<int, kLegCount> kOther{kFrontRight, kFrontLeft, kRearRight, kRearLeft};
  return kOther[leg];
}
int ipsilateral(int leg) {
  constexpr std::array<int, kLegCount> kOther{kRearLeft, kRearRight, kFrontLeft, kFrontRight};
  return kOther[leg];
}
int diagonal(int leg) {
  constexpr std::array<int, kLegCount> kOther{kRearRight, kRearLeft, kFrontRight, kFrontLeft};
  return kOther[leg];
}

}  // namespace

MogliCpg::MogliCpg(const MogliCpgConfig& config) : config_(config) {
  const float h = config_.substep_ms;
  synapse_decay_ = std::exp(-h / config_.synapse_decay_ms);
  synapse_rise_ = 1.0f - std::exp(-h / config_.synapse_rise_ms);
  adaptation_decay_ = std::exp(-h / config_.adaptation_decay_ms);
  rate_decay_ = std::pow(config_.rate_decay_per_window, h / config_.rate_window_ms);
  // Steady state r = spikes per ms.
  rate_increment_ = (1.0f - rate_decay_) / h;
  output_decay_ = std::pow(config_.output_decay_per_window, h / config_.rate_window_ms);
  knee_lead_decay_ = std::exp(-h / config_.knee_lead_decay_ms);

  auto set = [&](int target, int source, float w) {
    prior_[target * kMotorCount + source] = w;
    prior_[source * kMotorCount + target] = w;
  };
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int kind : {kPitch, kKnee}) {
      const float scale = kind == kKnee ? config_.knee_pattern_fraction : 1.0f;
      const int j = joint_index(leg, kind);
      set(j, joint_index(contralateral(leg), kind), scale * config_.contralateral_coupling);
      set(j, joint_index(ipsilateral(leg), kind), scale * config_.ipsilateral_coupling);
      set(j, joint_index(diagonal(leg), kind), scale * config_.diagonal_coupling);
    }
    set(joint_index(leg, kYaw), joint_index(leg, kPitch), config_.hip_abduction_coupling);
  }
  reset();
}

void MogliCpg::reset() {
  state_ = State{};
  state_.coupling = prior_;
  state_.half_period_s = config_.initial_half_period_s;
  const float rest = config_.neuron.c - 10.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    const int leg = j / kJointsPerLeg;
    // Trot seed: FL and RR flexors (FR and RL extensors) get a head start.
    const bool flex_first = leg == kFrontLeft || leg == kRearRight;
    const int lead = flex_first ? flexor(j) : extensor(j);
    for (int n : {flexor(j), extensor(j)}) {
      state_.membrane_mv[n] = rest;
      state_.recovery[n] = config_.neuron.b * rest;
    }
    state_.synapse_drive[lead] = 2.0f;
    state_.synapse[lead] = 2.0f;
  }
  state_.fl_hip_flexing = 1;
}

void MogliCpg::reset(Random& random) {
  reset();
  for (int n = 0; n < kMogliNeuronCount; ++n) {
    state_.membrane_mv[n] = random.uniform(-70.0f, -50.0f);
    state_.recovery[n] = config_.neuron.b * state_.membrane_mv[n];
    state_.synapse_drive[n] = random.uniform(0.0f, 2.0f);
    state_.synapse[n] = state_.synapse_drive[n];
    state_.adaptation[n] = random.uniform(0.0f, 10.0f);
  }
}

float MogliCpg::tonic_drive(const CpgDrive& drive, bool left_side) const {
  const float amplitude = drive.amplitude_scale;
  const float autonomy = amplitude < config_.stop_below_amplitude
                             ? config_.stop_drive_factor
                             : std::max(config_.autonomy_floor, amplitude);
  const float steer = std::clamp(drive.steer, -config_.max_steer, config_.max_steer);
  // + = left turn: the left half-centres get less drive.
  const float side =
      left_side ? 1.0f - config_.steer_drive * steer : 1.0f + config_.steer_drive * steer;
  const float base = config_.drive_base + config_.drive_per_norepinephrine * drive.norepinephrine;
  return std::max(0.0f, base * std::max(0.0f, drive.frequency_scale) * autonomy * side);
}

float MogliCpg::output_gain() const {
  const float maturity =
      std::min(1.0f, static_cast<float>(state_.maturation_step) /
                         static_cast<float>(std::max(1, config_.maturation_steps)));
  return config_.gain_start + (config_.gain_mature - config_.gain_start) * maturity;
}

void MogliCpg::substep(const std::array<float, kLegCount>& drive_current, bool reverse) {
  State& s = state_;
  const MogliCpgConfig& c = config_;

  // Inputs from the state at the start of the substep (all neurons update together).
  std::array<float, kMotorCount> activity{};
  for (int j = 0; j < kMotorCount; ++j) {
    activity[j] = s.synapse[flexor(j)] - s.synapse[extensor(j)];
  }
  std::array<float, kMogliNeuronCount> current{};
  for (int j = 0; j < kMotorCount; ++j) {
    const float* row = &s.coupling[j * kMotorCount];
    float coupled = 0.0f;
    for (int k = 0; k < kMotorCount; ++k) coupled += row[k] * activity[k];
    coupled *= c.coupling_current;
    const int leg = j / kJointsPerLeg;
    if (j % kJointsPerLeg == kKnee) {
      const float lead = -c.knee_lead_current * s.hip_integral[leg];
      // Walking backwards the knee follows the hip in phase: the foot lifts on the way back.
      coupled += reverse ? -lead : lead;
    }
    const float tonic = drive_current[leg];
    current[flexor(j)] = tonic + coupled - c.inhibition_per_synapse * s.synapse[extensor(j)] -
                         c.adaptation_per_spike * s.adaptation[flexor(j)];
    current[extensor(j)] = tonic - coupled - c.inhibition_per_synapse * s.synapse[flexor(j)] -
                           c.adaptation_per_spike * s.adaptation[extensor(j)];
  }

  const float half = 0.5f * c.substep_ms;
  std::array<float, kMogliNeuronCount> spiked_now{};
  for (int n = 0; n < kMogliNeuronCount; ++n) {
    float v = s.membrane_mv[n];
    float u = s.recovery[n];
    // Bounded input and membrane keep the explicit integration finite whatever the
    // coupling and drive do.
    const float input = std::clamp(current[n], -c.max_input_current, c.max_input_current);
    v += half * (0.04f * v * v + 5.0f * v + 140.0f - u + input);
    if (v < c.spike_peak_mv) v += half * (0.04f * v * v + 5.0f * v + 140.0f - u + input);
    v = std::max(v, c.membrane_floor_mv);
    u += c.substep_ms * c.neuron.a * (c.neuron.b * v - u);
    const bool spike = v >= c.spike_peak_mv;
    if (spike) {
      v = c.neuron.c;
      u += c.neuron.d;
    }
    s.membrane_mv[n] = v;
    s.recovery[n] = u;
    const float spiked = spike ? 1.0f : 0.0f;
    spiked_now[n] = spiked;
    s.synapse_drive[n] = synapse_decay_ * s.synapse_drive[n] + spiked;
    s.synapse[n] += synapse_rise_ * (s.synapse_drive[n] - s.synapse[n]);
    s.adaptation[n] = adaptation_decay_ * s.adaptation[n] + spiked;
    s.rate[n] = rate_decay_ * s.rate[n] + rate_increment_ * spiked;
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    const int hip = joint_index(leg, kPitch);
    s.hip_integral[leg] = knee_lead_decay_ * s.hip_integral[leg] +
                          (spiked_now[flexor(hip)] - spiked_now[extensor(hip)]);
  }
  for (int j = 0; j < kMotorCount; ++j) {
    s.output_ema[j] = output_decay_ * s.output_ema[j] +
                      (1.0f - output_decay_) * (s.rate[flexor(j)] - s.rate[extensor(j)]);
  }
}

void MogliCpg::track_phase(float dt_s) {
  // Phase 0 at the FL hip's switch to flexion, pi at its switch to extension; between
  // switches it advances at the pace of the last half-cycle (never past the next switch).
  State& s = state_;
  const float y = s.output_ema[joint_index(kFrontLeft, kPitch)];
  s.time_in_half_s += dt_s;
  const bool switch_to_flex = !s.fl_hip_flexing && y > config_.phase_switch_threshold;
  const bool switch_to_extend = s.fl_hip_flexing && y < -config_.phase_switch_threshold;
  if (switch_to_flex || switch_to_extend) {
    s.half_period_s = 0.5f * s.half_period_s + 0.5f * s.time_in_half_s;
    s.time_in_half_s = 0.0f;
    s.fl_hip_flexing = switch_to_flex ? 1 : 0;
  }
  const float progress = std::min(0.99f, s.time_in_half_s / std::max(1e-3f, s.half_period_s));
  s.phase_rad = (s.fl_hip_flexing ? 0.0f : kPi) + kPi * progress;
}

void MogliCpg::step(const CpgDrive& drive, float dt_s, JointArray& out) {
  State& s = state_;
  const MogliCpgConfig& c = config_;

  std::array<float, kLegCount> drive_current{};
  for (int leg = 0; leg < kLegCount; ++leg) {
    drive_current[leg] = c.current_per_drive * tonic_drive(drive, is_left_leg(leg));
  }

  // Neuron time runs at wall-clock speed x frequency_scale: the half-centre period is
  // set by its time constants (as in Matsuoka's oscillator), not by the drive level.
  const float clock = std::clamp(drive.frequency_scale, c.min_clock, c.max_clock);
  s.substep_carry_ms += 1000.0f * std::max(0.0f, dt_s) * clock;
  int substeps = static_cast<int>(s.substep_carry_ms / c.substep_ms);
  s.substep_carry_ms -= static_cast<float>(substeps) * c.substep_ms;
  substeps = std::min(substeps, c.max_substeps_per_step);
  for (int i = 0; i < substeps; ++i) substep(drive_current, drive.reverse);

  // Eligibility of co-activity, once per control step.
  std::array<float, kMotorCount> h{};
  for (int j = 0; j < kMotorCount; ++j) h[j] = s.rate[flexor(j)] - s.rate[extensor(j)];
  for (int j = 0; j < kMotorCount; ++j) {
    for (int k = 0; k < kMotorCount; ++k) {
      float& e = s.eligibility[j * kMotorCount + k];
      e = c.eligibility_decay * e + h[j] * h[k];
    }
  }

  if (s.maturation_step < c.maturation_steps) ++s.maturation_step;
  track_phase(dt_s);

  const float gain = output_gain();
  JointArray brainstem;
  brainstem_gain(drive, brainstem);
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      const int j = joint_index(leg, kind);
      const float u = s.output_ema[j] * gain * c.joint_factor[kind] * brainstem[j];
      out[j] = std::clamp(u, -1.0f, 1.0f);
    }
  }
}

void MogliCpg::brainstem_gain(const CpgDrive& drive, JointArray& gain) const {
  const MogliCpgConfig& c = config_;
  const float steer = std::clamp(drive.steer, -c.max_steer, c.max_steer);
  const float inhibition = std::clamp(drive.inhibition, 0.0f, 1.0f);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const float side =
        is_left_leg(leg) ? 1.0f - c.steer_amplitude * steer : 1.0f + c.steer_amplitude * steer;
    for (int kind = 0; kind < kJointsPerLeg; ++kind)
      gain[joint_index(leg, kind)] = side * inhibition;
  }
}

void MogliCpg::learn(float modulation) {
  State& s = state_;
  const MogliCpgConfig& c = config_;
  for (int j = 0; j < kMotorCount; ++j) {
    for (int k = 0; k < kMotorCount; ++k) {
      const int i = j * kMotorCount + k;
      // The wiring is innate, its strengths are learned: joints that the prior does not
      // connect stay unconnected (no self-coupling either).
      if (prior_[i] == 0.0f) continue;
      const float change = std::clamp(c.learning_rate * modulation * s.eligibility[i],
                                      -c.max_weight_change, c.max_weight_change);
      float w = s.coupling[i] + change;
      w = prior_[i] + c.weight_retention * (w - prior_[i]);
      s.coupling[i] = std::clamp(w, c.weight_min, c.weight_max);
    }
  }
}

void MogliCpgConfig::validate() const {
  ConfigCheck check("mogli_cpg");
  // The reset lies between the membrane floor and the spike peak, or a neuron fires on
  // every substep.
  check.positive("neuron.a", neuron.a)
      .finite("neuron.a", neuron.a)
      .finite("neuron.b", neuron.b)
      .finite("neuron.c", neuron.c)
      .finite("neuron.d", neuron.d)
      .finite("spike_peak_mv", spike_peak_mv)
      .positive("substep_ms", substep_ms)
      .finite("substep_ms", substep_ms)
      .at_least("max_substeps_per_step", max_substeps_per_step, 1)
      .positive("max_input_current", max_input_current)
      .finite("membrane_floor_mv", membrane_floor_mv)
      .below("membrane_floor_mv", membrane_floor_mv, "neuron.c", neuron.c)
      .below("neuron.c", neuron.c, "spike_peak_mv", spike_peak_mv);
  check.finite_non_negative("drive_base", drive_base)
      .finite_non_negative("drive_per_norepinephrine", drive_per_norepinephrine)
      .in_range("autonomy_floor", autonomy_floor, 0, 1)
      .non_negative("stop_below_amplitude", stop_below_amplitude)
      .in_range("stop_drive_factor", stop_drive_factor, 0, 1)
      .finite_non_negative("current_per_drive", current_per_drive);
  check.finite_non_negative("inhibition_per_synapse", inhibition_per_synapse)
      .positive("synapse_decay_ms", synapse_decay_ms)
      .positive("synapse_rise_ms", synapse_rise_ms)
      .finite_non_negative("adaptation_per_spike", adaptation_per_spike)
      .positive("adaptation_decay_ms", adaptation_decay_ms)
      .positive("rate_window_ms", rate_window_ms)
      .in_range("rate_decay_per_window", rate_decay_per_window, 0, 1)
      .in_range("output_decay_per_window", output_decay_per_window, 0, 1);
  check.finite("contralateral_coupling", contralateral_coupling)
      .finite("ipsilateral_coupling", ipsilateral_coupling)
      .finite("diagonal_coupling", diagonal_coupling)
      .finite("hip_abduction_coupling", hip_abduction_coupling)
      .in_range("knee_pattern_fraction", knee_pattern_fraction, 0, 1)
      .finite_non_negative("coupling_current", coupling_current)
      .positive("knee_lead_decay_ms", knee_lead_decay_ms)
      .finite_non_negative("knee_lead_current", knee_lead_current);
  check.finite_non_negative("gain_start", gain_start)
      .finite_non_negative("gain_mature", gain_mature)
      .at_least("maturation_steps", maturation_steps, 0);
  for (std::size_t kind = 0; kind < joint_factor.size(); ++kind) {
    check.finite_non_negative("joint_factor[" + std::to_string(kind) + "]", joint_factor[kind]);
  }
  // Steer within +-1 and both steer factors within [0, 1] keep each side's drive and
  // amplitude factor (1 -+ factor x steer) >= 0.
  check.in_range("max_steer", max_steer, 0, 1)
      .in_range("steer_drive", steer_drive, 0, 1)
      .in_range("steer_amplitude", steer_amplitude, 0, 1);
  check.in_range("eligibility_decay", eligibility_decay, 0, 1)
      .in_range("learning_rate", learning_rate, 0, 1)
      .non_negative("max_weight_change", max_weight_change)
      .in_range("weight_retention", weight_retention, 0, 1)
      .finite("weight_min", weight_min)
      .finite("weight_max", weight_max)
      .not_above("weight_min", weight_min, "weight_max", weight_max);
  check.positive("initial_half_period_s", initial_half_period_s)
      .finite("initial_half_period_s", initial_half_period_s)
      .non_negative("phase_switch_threshold", phase_switch_threshold)
      .non_negative("min_clock", min_clock)
      .finite("max_clock", max_clock)
      .not_above("min_clock", min_clock, "max_clock", max_clock);
}

}  // namespace flocke
