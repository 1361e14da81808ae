// The brain's control step.
#include "core/brain.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/config_check.h"
#include "proto/error.h"

namespace flocke {
namespace {

// The topology needs only the preset (an unknown one is refused here as validate() would
// refuse it); the constructor validates the whole configuration once, before any part.
std::pair<Topology, Random> fresh_topology(const BrainConfig& config) {
  Random random(config.seed);
  Topology topology = build_topology(preset_by_name(config.preset), random);
  return {std::move(topology), random};
}

const BrainConfig& validated(const BrainConfig& config) {
  config.validate();
  return config;
}

}  // namespace

void BrainConfig::validate() const {
  preset_by_name(preset);  // Error(kInvalidArgument) naming the known presets
  ConfigCheck("brain")
      .require(cpg == CpgKind::kSine || cpg == CpgKind::kFreenove || cpg == CpgKind::kMogli, "cpg",
               static_cast<int>(cpg), "be sine (0), freenove (1) or mogli (2)")
      .require(blend == BlendMode::kAdditive || blend == BlendMode::kLinear, "blend",
               static_cast<int>(blend), "be additive or linear")
      .positive("body_mass_kg", body_mass_kg)
      .positive("standing_height_m", standing_height_m)
      .finite("tonic_current", tonic_current)
      .finite("purkinje_drive", purkinje_drive)
      .finite("nuclear_drive", nuclear_drive)
      .finite_non_negative("golgi_inhibition", golgi_inhibition)
      .in_range("reward_baseline_rate", reward_baseline_rate, 0.0, 1.0)
      .in_range("obstacle_brake_max", obstacle_brake_max, 0.0, 1.0)
      .finite_non_negative("obstacle_brake_gain", obstacle_brake_gain);
  network.validate();
  rstdp.validate();
  encoder.validate();
  decoder.validate();
  cerebellum.validate();
  olive.validate();
  gate.validate();
  neuromodulators.validate();
  reward.validate();
  spinal_cpg.validate();
  freenove_cpg.validate();
  mogli_cpg.validate();
  posture.validate();
  obstacle.validate();
  avoidance.validate();
  vor.validate();
  phototaxis.validate();
  light_memory.validate();
  run_and_tumble.validate();
}

std::string_view cpg_kind_name(CpgKind kind) {
  switch (kind) {
    case CpgKind::kSine: return "sine";
    case CpgKind::kFreenove: return "freenove";
    case CpgKind::kMogli: return "mogli";
  }
  return "?";
}

CpgKind cpg_kind_from_name(std::string_view name) {
  if (name == "sine") return CpgKind::kSine;
  if (name == "freenove") return CpgKind::kFreenove;
  if (name == "mogli") return CpgKind::kMogli;
  throw Error(ErrorKind::kInvalidArgument,
              "unknown CPG '" + std::string(name) + "' (known: sine, freenove, mogli)");
}

Brain::Brain(const BrainConfig& config) : Brain(config, fresh_topology(config)) {}

Brain::Brain(const BrainConfig& config, std::pair<Topology, Random>&& seeded)
    : Brain(config, std::move(seeded.first), seeded.second) {}

Brain::Brain(const BrainConfig& config, Topology topology, Random random)
    : config_(validated(config)),
      random_(random),
      network_(std::move(topology), config_.network),
      decoder_(config_.decoder, network_.topology()),
      cerebellum_(config_.cerebellum, network_.topology().range(Population::kGranule).size,
                  random_),
      olive_(config_.olive, config_.standing_height_m),
      gate_(config_.gate),
      neuromodulators_(config_.neuromodulators),
      reward_(config_.reward),
      spinal_cpg_(config_.spinal_cpg),
      freenove_cpg_(config_.freenove_cpg),
      mogli_cpg_(config_.mogli_cpg),
      posture_(config_.posture, config_.body_mass_kg),
      obstacle_(config_.obstacle),
      avoidance_(config_.avoidance),
      vor_(config_.vor),
      phototaxis_(config_.phototaxis),
      light_memory_(config_.light_memory),
      run_and_tumble_(config_.run_and_tumble) {
  if (config_.preset != network_.topology().preset.name) {
    throw Error(ErrorKind::kInvalidArgument, "brain configuration of preset '" + config_.preset +
                                                 "' on a topology of preset '" +
                                                 network_.topology().preset.name + "'");
  }
  if (network_.topology().range(Population::kOutput).size != kMotorCount) {
    throw Error(ErrorKind::kInvalidArgument,
                "topology '" + config_.preset + "' must have 12 output neurons");
  }
  if (network_.topology().range(Population::kMossyFibre).size != kInputChannelCount) {
    throw Error(ErrorKind::kInvalidArgument,
                "topology '" + config_.preset + "' must have 48 mossy fibres");
  }
}

// Spiking fraction of the last substep over the cells that take part in the network
// (MF, OUT, GrC, GoC, MH): PkC and DCN only mirror the cerebellum's state, so counting
// their tonic firing would hide what the network does.
float Brain::network_firing_fraction() const {
  const Topology& t = network_.topology();
  const auto& spiked = network_.state().spiked;
  float spikes = 0.0f;
  int neurons = 0;
  for (Population p : {Population::kMossyFibre, Population::kOutput, Population::kGranule,
                       Population::kGolgi, Population::kMotorHidden}) {
    const auto r = t.range(p);
    spikes += spiked.segment(r.begin, r.size).sum();
    neurons += r.size;
  }
  return neurons > 0 ? spikes / static_cast<float>(neurons) : 0.0f;
}

void Brain::begin_session() { counters_.session_steps = 0; }

void Brain::end_session() { ++counters_.session_count; }

void Brain::reset_episode() {
  cerebellum_.reset_episode();
  olive_.reset_episode();
  avoidance_.reset_episode();
  posture_.reset();
  task_error_.reset();
}

float Brain::cpg_phase_rad() const {
  switch (config_.cpg) {
    case CpgKind::kSine: return spinal_cpg_.phase_rad();
    case CpgKind::kFreenove: return freenove_cpg_.phase_rad();
    case CpgKind::kMogli: return mogli_cpg_.phase_rad();
  }
  return 0.0f;
}

// Brainstem steering: VOR towards a ball, phototaxis with light memory and
// run-and-tumble towards a light, and the obstacle turn. > 0 turns left.
float Brain::steering_command(const Sensors& s) {
  const float w = gate_.cpg_weight();
  float steer = s.ball_visible ? vor_.update(s.ball_heading, s.upright, w, olive_.vor_modulation())
                               : vor_.relax();
  const bool remembering =
      light_memory_.update(s.yaw_rad, s.light_heading, s.light_brightness, s.dt_s);
  if (s.light_brightness > config_.phototaxis.min_brightness) {
    steer += phototaxis_.update(s.yaw_rad, s.light_heading, s.light_brightness, s.dt_s);
  } else if (remembering) {
    steer += phototaxis_.steer_to_yaw(light_memory_.target_yaw(), s.yaw_rad, s.dt_s);
  } else {
    steer += phototaxis_.relax();
  }
  steer += run_and_tumble_.update(s.light_brightness, s.light_heading);
  return steer;
}

// External currents of this step: sensor channels into the mossy fibres, tonic drive on
// granule and motor-hidden cells, and the cerebellum's Purkinje and DCN state into the
// SNN's PkC and DCN cells (so their spikes show the cerebellum's activity).
void Brain::drive_network(const Sensors& s) {
  encode_sensors(s, cpg_phase_rad(), channels_);
  apply_vision_boost(loop_.previous_task_error, config_.encoder, channels_);

  const Topology& t = network_.topology();
  Eigen::ArrayXf& external = network_.external_current();
  const auto mf = t.range(Population::kMossyFibre);
  for (int c = 0; c < kInputChannelCount; ++c)
    external[mf.begin + c] = channel_current(channels_[c], config_.encoder);
  // Golgi feedback: a raised granule threshold (too many active granule cells) becomes an
  // inhibitory bias, so the Golgi controller sets the sparseness of the Izhikevich GrC.
  const auto grc = t.range(Population::kGranule);
  const float golgi_bias = config_.golgi_inhibition * (cerebellum_.granule_threshold() -
                                                       config_.cerebellum.granule_threshold_base);
  external.segment(grc.begin, grc.size).setConstant(config_.tonic_current - golgi_bias);
  const auto mh = t.range(Population::kMotorHidden);
  external.segment(mh.begin, mh.size).setConstant(config_.tonic_current);
  const auto pkc = t.range(Population::kPurkinje);
  const auto& purkinje = cerebellum_.state();
  for (int k = 0; k < pkc.size && k < kPurkinjeCount; ++k) {
    external[pkc.begin + k] = config_.purkinje_drive * purkinje.v_soma[k];
  }
  const auto dcn = t.range(Population::kNuclear);
  for (int k = 0; k < dcn.size && k < kPurkinjeCount; ++k) {
    external[dcn.begin + k] = config_.nuclear_drive * purkinje.dcn[k];
  }
}

// The obstacle reflex's inhibition, and the DCN -> CPG brake: a rebounding DCN under an
// obstacle climbing fibre slows the gait (reference §6).
float Brain::gait_amplitude(float obstacle_amplitude) const {
  const float obstacle_cf = olive_.state().obstacle_cf;
  float rebound = 0.0f;
  for (float b : cerebellum_.rebound()) rebound = std::max(rebound, b);
  float brake = 1.0f;
  if (obstacle_cf > config_.olive.cf_threshold && rebound > 0.01f) {
    brake = 1.0f - std::min(config_.obstacle_brake_max,
                            config_.obstacle_brake_gain * rebound * obstacle_cf);
  }
  return std::min(obstacle_amplitude, brake);
}

void Brain::step_cpg(const CpgDrive& drive, float dt_s) {
  switch (config_.cpg) {
    case CpgKind::kSine: spinal_cpg_.step(drive, dt_s, cpg_output_); break;
    case CpgKind::kFreenove: freenove_cpg_.step(drive, dt_s, cpg_output_); break;
    case CpgKind::kMogli: mogli_cpg_.step(drive, dt_s, cpg_output_); break;
  }
}

void Brain::cpg_brainstem_gain(const CpgDrive& drive, JointArray& gain) const {
  switch (config_.cpg) {
    case CpgKind::kSine: spinal_cpg_.brainstem_gain(drive, gain); break;
    case CpgKind::kFreenove: freenove_cpg_.brainstem_gain(drive, gain); break;
    case CpgKind::kMogli: mogli_cpg_.brainstem_gain(drive, gain); break;
  }
}

// One control step as its pipeline (DESIGN.md "The brain's step"); each stage reads the
// neuromodulator levels as the previous step left them, and only learning changes them.
void Brain::step(const Sensors& raw, MotorCommand& command) {
  report_.missing_readings = sensor_guard_.admit(raw, sensors_);
  if (obstacle_.echo_is_target(sensors_)) sensors_.range_m = kRangeMaxM;  // walk up to the ball
  const Sensors& s = sensors_;
  ++counters_.session_steps;
  const std::uint64_t step_index = counters_.total_steps++;

  const BrainstemOutput brainstem = step_brainstem(s);
  step_network(s);
  step_cerebellum(s, step_index);
  const MotorOutput motor = step_motor(s, brainstem, command);
  const LearningOutput learning = step_learning(s);

  loop_.previous_command = command;
  loop_.previous_steer = brainstem.steer;
  loop_.previous_task_error = learning.task_error;
  write_report(brainstem, motor, learning);
}

// Obstacle reflex and steering. The reflex's turn teaches the avoidance microzone, whose
// learnt turn (same side) comes earlier with experience.
Brain::BrainstemOutput Brain::step_brainstem(const Sensors& s) {
  BrainstemOutput out;
  out.obstacle = obstacle_.respond(s.range_m);
  const float reflex_turn = config_.obstacle.turn_gain > 0.0f
                                ? std::abs(out.obstacle.steer) / config_.obstacle.turn_gain
                                : 0.0f;
  out.avoidance_turn = avoidance_.update(s.range_m, reflex_turn);
  const float turn_side = config_.obstacle.turn_left ? 1.0f : -1.0f;
  out.steer = steering_command(s) + out.obstacle.steer +
              (out.obstacle.reverse ? 0.0f : turn_side * out.avoidance_turn);
  return out;
}

// The spiking network's substeps on this step's currents, and the actor decoded from the
// output cells.
void Brain::step_network(const Sensors& s) {
  drive_network(s);
  network_.run_step(neuromodulators_.state().norepinephrine, random_);
  // A body that cannot measure its speed (hardware) cannot reward the noise: no exploration.
  decoder_.decode(network_.step_spike_count().data(), config_.network.substeps_per_step, actor_,
                  random_, std::isfinite(s.forward_velocity_m_s));
}

// The olive's error signals, and the cerebellum on this step's granule activity.
void Brain::step_cerebellum(const Sensors& s, std::uint64_t step_index) {
  const auto& mod = neuromodulators_.state();
  const ClimbingFibres& cf = olive_.update(s, loop_.previous_command, loop_.previous_steer,
                                           step_index, mod.norepinephrine);
  const auto grc = network_.topology().range(Population::kGranule);
  cerebellum_.update(std::span<const float>(network_.step_spike_count().data() + grc.begin,
                                            static_cast<std::size_t>(grc.size)),
                     config_.network.substeps_per_step, cf, mod.dopamine, s.upright);
}

// Pattern generator, reflexes, gate and the blend into the motor command.
Brain::MotorOutput Brain::step_motor(const Sensors& s, const BrainstemOutput& brainstem,
                                     MotorCommand& command) {
  CpgDrive drive;
  drive.steer = brainstem.steer;
  drive.norepinephrine = neuromodulators_.state().norepinephrine;
  drive.inhibition = gait_amplitude(brainstem.obstacle.amplitude);
  drive.reverse = brainstem.obstacle.reverse;
  drive.maturity_limit = config_.cpg_only ? 1.0f : gate_.competence();
  step_cpg(drive, s.dt_s);
  // Steering and reflex inhibition stay the brainstem's: they scale the network's pattern
  // as they scale the CPG's (the readout learns the pattern under them).
  cpg_brainstem_gain(drive, brainstem_gain_);
  // Reward learning pays for speed, so it must not learn against a reflex that brakes,
  // backs off or turns the gait: it learns only while the brainstem lets the gait run.
  gait_runs_free_ =
      !drive.reverse && *std::min_element(brainstem_gain_.begin(), brainstem_gain_.end()) >= 0.9f;
  for (int j = 0; j < kMotorCount; ++j)
    actor_[j] = std::clamp(actor_[j] * brainstem_gain_[j], -1.0f, 1.0f);
  reflex_ = posture_.update(s);
  float actor_dot_cpg = 0.0f, cpg_dot_cpg = 0.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    actor_dot_cpg += actor_[j] * cpg_output_[j];
    cpg_dot_cpg += cpg_output_[j] * cpg_output_[j];
  }
  // A CPG at rest (stopped by the obstacle reflex) says nothing about the actor's skill.
  const float projection = cpg_dot_cpg > kMotorCount * 1e-4f
                               ? actor_dot_cpg / cpg_dot_cpg
                               : std::numeric_limits<float>::quiet_NaN();
  gate_.update(s.upright, s.fallen, s.forward_velocity_m_s, projection);
  MotorOutput out{config_.cpg_only ? 1.0f : gate_.cpg_weight(), drive.inhibition};
  blend_motor_command(config_.blend, out.cpg_weight, cpg_output_, actor_, cerebellum_.correction(),
                      reflex_, command);
  float actor_sum = 0.0f, command_sum = 0.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    actor_sum += std::abs((1.0f - out.cpg_weight) * actor_[j]);
    command_sum += std::abs(command.u[j]);
  }
  out.mean_abs_actor_part = actor_sum / kMotorCount;
  out.mean_abs_command = command_sum / kMotorCount;
  return out;
}

// Reward, errors, neuromodulators and learning: R-STDP learns from the reward minus its
// running baseline, and the Mogli oscillator's coupling from the same signal.
Brain::LearningOutput Brain::step_learning(const Sensors& s) {
  LearningOutput out;
  out.reward = reward_.compute(s);
  out.task_error = task_error_.compute(s.ball_visible, s.ball_distance_m, s.ball_heading);
  out.prediction_error = s.ball_visible ? out.task_error : olive_.state().forward_error_mean;
  if (!loop_.reward_baseline_primed) {
    loop_.reward_baseline = out.reward;
    loop_.reward_baseline_primed = 1;
  }
  out.modulation_reward = out.reward - loop_.reward_baseline;
  loop_.reward_baseline += config_.reward_baseline_rate * (out.reward - loop_.reward_baseline);
  neuromodulators_.update(
      out.reward, std::abs(out.prediction_error) + (1.0f - std::clamp(s.upright, 0.0f, 1.0f)));
  out.synapses_changed = apply_rstdp(network_, out.modulation_reward, out.prediction_error,
                                     neuromodulators_.state().acetylcholine, config_.rstdp)
                             .synapses_changed;
  // Motor imitation at the CPG's share of the gait (the decoder keeps a floor under it),
  // and what the exploration earned for the gait (speed, staying up).
  decoder_.learn(cpg_output_, brainstem_gain_, gate_.cpg_share());
  if (gait_runs_free_)
    decoder_.learn_from_gait(s.forward_velocity_m_s, s.fallen ? 0.0f : s.upright);
  if (config_.cpg == CpgKind::kMogli) mogli_cpg_.learn(out.modulation_reward);
  return out;
}

void Brain::write_report(const BrainstemOutput& brainstem, const MotorOutput& motor,
                         const LearningOutput& learning) {
  const auto& mod = neuromodulators_.state();
  report_.reward = learning.reward;
  report_.modulation_reward = learning.modulation_reward;
  report_.prediction_error = learning.prediction_error;
  report_.task_error = learning.task_error;
  report_.competence = gate_.competence();
  report_.cpg_weight = motor.cpg_weight;
  report_.dopamine = mod.dopamine;
  report_.norepinephrine = mod.norepinephrine;
  report_.acetylcholine = mod.acetylcholine;
  report_.serotonin = mod.serotonin;
  report_.firing_fraction = network_firing_fraction();
  report_.mean_abs_correction = cerebellum_.mean_abs_correction();
  report_.steer = brainstem.steer;
  report_.avoidance_turn = brainstem.avoidance_turn;
  report_.gait_amplitude = motor.gait_amplitude;
  report_.mean_abs_actor_part = motor.mean_abs_actor_part;
  report_.mean_abs_command = motor.mean_abs_command;
  report_.synapses_changed = learning.synapses_changed;
}

}  // namespace flocke
