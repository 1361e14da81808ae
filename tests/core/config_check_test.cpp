// Every part's Config validates itself where it is declared (config_check.h): the defaults
// and the values ablations and tests set pass; NaN in any float field and -1 in any integer
// field is refused naming that field; each kind of rule refuses a representative bad value
// of each part; and the ConfigCheck helper's rules and message format.
#include "core/config_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/ablation.h"
#include "core/avoidance_microzone.h"
#include "core/cerebellum.h"
#include "core/competence_gate.h"
#include "core/freenove_cpg.h"
#include "core/freenove_ik.h"
#include "core/inferior_olive.h"
#include "core/mogli_cpg.h"
#include "core/motor_decoder.h"
#include "core/neuromodulators.h"
#include "core/obstacle_reflex.h"
#include "core/posture_reflexes.h"
#include "core/reward.h"
#include "core/reward_modulated_stdp.h"
#include "core/run_and_tumble.h"
#include "core/sensor_encoder.h"
#include "core/spiking_network.h"
#include "core/spinal_cpg.h"
#include "core/steering.h"
#include "proto/error.h"

namespace flocke {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

// What validate() says of a configuration: "" when it passes, else the message of the
// Error it threw (which must be of kind kInvalidArgument).
template <class Config>
std::string refusal(const Config& config) {
  try {
    config.validate();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument) << e.what();
    return e.what();
  }
  return "";
}

// One field of a configuration, reached through an accessor so that nested fields
// (ik.l2_mm, neuron.a) and array elements (joint_factor[1]) are listed like the others.
template <class Config, class T>
struct Field {
  const char* name;
  T& (*get)(Config&);
};

// A part's fields, written once: every float and integer field, and the count of bool
// switches (which have no range), so that FieldTablesListEveryField notices a new field.
template <class ConfigType>
struct Part {
  using Config = ConfigType;
  const char* name;
  std::vector<Field<ConfigType, float>> floats;
  std::vector<Field<ConfigType, int>> ints;
  int bools = 0;
};

// The tables are kept packed (clang-format would give each field a line of its own).
// clang-format off
#define F(field) Field<C, float>{#field, [](C& c) -> float& { return c.field; }}
#define I(field) Field<C, int>{#field, [](C& c) -> int& { return c.field; }}

Part<AvoidanceMicrozoneConfig> avoidance_part() {
  using C = AvoidanceMicrozoneConfig;
  return {"avoidance",
          {F(first_centre_m), F(centre_spacing_m), F(tuning_width_m), F(range_max_m),
           F(eligibility_decay), F(ltd_rate), F(ltp_rate), F(turn_gain)},
          {},
          0};
}

Part<CerebellumConfig> cerebellum_part() {
  using C = CerebellumConfig;
  return {"cerebellum",
          {F(readout_decay), F(active_rate), F(target_sparseness), F(golgi_rate), F(golgi_bias_min),
           F(golgi_bias_max), F(golgi_gain), F(granule_threshold_base), F(granule_threshold_min),
           F(pf_probability), F(weight_spread_lo), F(weight_spread_hi), F(weight_max),
           F(eligibility_decay), F(reset_rate_level), F(tau_apical), F(tau_basal), F(tau_soma),
           F(apical_to_soma), F(basal_to_soma), F(spike_threshold), F(activity_decay),
           F(calcium_decay), F(calcium_per_cf), F(calcium_cf_threshold), F(calcium_max),
           F(ltd_rate), F(ltp_rate), F(da_ltd_suppression), F(ltd_floor), F(da_ltp_gain),
           F(ltp_calcium_max), F(p_apical_weight), F(p_calcium_weight), F(p_activity_weight),
           F(p_max), F(rebound_decay), F(rebound_gain), F(dcn_tonic), F(dcn_inhibition), F(dcn_min),
           F(dcn_max), F(mix_end)},
          {I(refractory_steps), I(ramp_steps)},
          0};
}

Part<CompetenceGateConfig> gate_part() {
  using C = CompetenceGateConfig;
  return {"gate",
          {F(tracking_rate), F(upright_threshold), F(competence_loss_per_fall), F(cpg_weight_start),
           F(cpg_weight_slope), F(cpg_weight_floor), F(moving_speed_m_s), F(velocity_smoothing),
           F(actor_skill_full), F(skill_smoothing), F(max_speed_m_s)},
          {I(ramp_steps), I(streak_loss_per_fall)},
          0};
}

Part<FreenoveCpgConfig> freenove_cpg_part() {
  using C = FreenoveCpgConfig;
  return {"freenove_cpg",
          {F(frequency_hz), F(speed), F(stride_mm), F(lift_mm), F(initial_phase_rad), F(max_steer),
           F(ik.l1_mm), F(ik.l2_mm), F(ik.l3_mm), F(ik.stand_left.x_mm), F(ik.stand_left.y_mm),
           F(ik.stand_left.z_mm), F(units.yaw_rad), F(units.pitch_rad), F(units.knee_rad)},
          {},
          1};
}

Part<FreenoveIkConfig> freenove_cpg_ik_part() {
  using C = FreenoveIkConfig;
  return {"freenove_cpg.ik",
          {F(l1_mm), F(l2_mm), F(l3_mm), F(stand_left.x_mm), F(stand_left.y_mm),
           F(stand_left.z_mm)},
          {},
          1};
}

Part<InferiorOliveConfig> olive_part() {
  using C = InferiorOliveConfig;
  return {"olive",
          {F(cf_threshold), F(roll_scale), F(roll_gain), F(pitch_scale), F(pitch_gain),
           F(low_height_fraction), F(height_scale_m), F(height_gain), F(yaw_rate_scale),
           F(yaw_rate_gain), F(lateral_scale), F(lateral_gain), F(vestibular_decay),
           F(vestibular_scale), F(vestibular_roll_gain), F(vestibular_pitch_gain),
           F(desired_velocity_min), F(desired_velocity_per_ne), F(velocity_push_gain),
           F(velocity_pull_gain), F(forward_gain_init), F(forward_gain_rate), F(forward_gain_min),
           F(forward_gain_max), F(forward_error_scale), F(forward_cf_gain), F(heading_gain_init),
           F(heading_gain_rate), F(heading_gain_min), F(heading_gain_max), F(steer_min),
           F(vor_decay), F(vor_rate), F(vor_limit), F(collision_m), F(danger_m), F(warning_m),
           F(collision_push), F(collision_pull), F(danger_gain), F(danger_span_m),
           F(danger_pull_ratio), F(warning_gain), F(warning_span_m), F(warning_pull_ratio)},
          {I(balance_period), I(velocity_period), I(forward_model_period), I(forward_model_phase)},
          0};
}

Part<MogliCpgConfig> mogli_cpg_part() {
  using C = MogliCpgConfig;
  return {"mogli_cpg",
          {F(spike_peak_mv), F(substep_ms), F(max_input_current), F(membrane_floor_mv),
           F(drive_base), F(drive_per_norepinephrine), F(autonomy_floor), F(stop_below_amplitude),
           F(stop_drive_factor), F(current_per_drive), F(inhibition_per_synapse),
           F(synapse_decay_ms), F(synapse_rise_ms), F(adaptation_per_spike), F(adaptation_decay_ms),
           F(rate_window_ms), F(rate_decay_per_window), F(output_decay_per_window),
           F(contralateral_coupling), F(ipsilateral_coupling), F(diagonal_coupling),
           F(hip_abduction_coupling), F(knee_pattern_fraction), F(coupling_current),
           F(knee_lead_decay_ms), F(knee_lead_current), F(gain_start), F(gain_mature), F(max_steer),
           F(steer_drive), F(steer_amplitude), F(eligibility_decay), F(learning_rate),
           F(max_weight_change), F(weight_retention), F(weight_min), F(weight_max),
           F(initial_half_period_s), F(phase_switch_threshold), F(min_clock), F(max_clock),
           F(neuron.a), F(neuron.b), F(neuron.c), F(neuron.d), F(joint_factor[0]),
           F(joint_factor[1]), F(joint_factor[2])},
          {I(max_substeps_per_step), I(maturation_steps)},
          0};
}

Part<MotorDecoderConfig> decoder_part() {
  using C = MotorDecoderConfig;
  return {"decoder",
          {F(rate_smoothing), F(mean_smoothing), F(gain), F(imitation_rate), F(imitation_floor),
           F(weight_limit), F(reward_rate), F(exploration_sd), F(exploration_smoothing),
           F(eligibility_smoothing), F(upright_weight), F(reward_baseline_rate)},
          {},
          0};
}

Part<NeuromodulatorConfig> neuromodulators_part() {
  using C = NeuromodulatorConfig;
  return {"neuromodulators",
          {F(valence_smoothing), F(arousal_smoothing), F(reward_scale)},
          {},
          0};
}

Part<ObstacleReflexConfig> obstacle_part() {
  using C = ObstacleReflexConfig;
  return {"obstacle",
          {F(range_max_m), F(reverse_below_m), F(reverse_speed), F(stop_below_m), F(slow_below_m),
           F(min_amplitude), F(turn_gain), F(target_echo_max_heading), F(target_echo_depth_m)},
          {},
          1};
}

Part<PostureReflexConfig> posture_part() {
  using C = PostureReflexConfig;
  return {"posture",
          {F(reference_mass_kg), F(gain_base), F(gain_span), F(gain_tilt_norm), F(supine_below),
           F(prone_below), F(crouch_below), F(standing_from), F(walking_speed_m_s), F(tlr_gain),
           F(righting_gain), F(extensor_gain), F(crossed_gain), F(kick_frequency_hz),
           F(kick_amplitude), F(vestibular_gain), F(vestibular_dead_zone_rad),
           F(vestibular_full_scale_rad), F(vestibular_standing), F(vestibular_righting),
           F(vestibular_destabilized), F(crossed_threshold_rad), F(crossed_ramp_rad),
           F(crossed_amount), F(crossed_walking), F(fade_min)},
          {I(min_steps_per_state), I(rolling_steps), I(pushing_up_steps), I(rising_steps),
           I(kick_onset_steps), I(fade_start_steps), I(fade_end_steps)},
          1};
}

Part<RewardConfig> reward_part() {
  using C = RewardConfig;
  return {"reward",
          {F(progress_gain), F(backward_extra_gain), F(upright_gain), F(stable_bonus_above),
           F(stable_bonus_gain), F(unstable_penalty_below), F(unstable_penalty_gain),
           F(recovery_gain)},
          {},
          1};
}

Part<RStdpConfig> rstdp_part() {
  using C = RStdpConfig;
  return {"rstdp",
          {F(base_rate), F(error_threshold), F(reward_share), F(error_share), F(max_weight_step),
           F(eligibility_clip), F(eligibility_keep), F(min_reward), F(min_error)},
          {},
          0};
}

Part<RunAndTumbleConfig> run_and_tumble_part() {
  using C = RunAndTumbleConfig;
  return {"run_and_tumble",
          {F(run_growth), F(rise_threshold), F(tumble_gain), F(tumble_min_brightness),
           F(tumble_min_offset), F(offset_dead_zone)},
          {I(run_steps), I(max_run_steps), I(sniff_steps), I(tumble_steps)},
          0};
}

Part<SensorEncoderConfig> encoder_part() {
  using C = SensorEncoderConfig;
  return {"encoder",
          {F(current_per_unit), F(vision_boost_threshold), F(vision_boost_gain)},
          {},
          0};
}

Part<SpikingNetworkConfig> network_part() {
  using C = SpikingNetworkConfig;
  return {"network",
          {F(trace_decay), F(eligibility_decay), F(noise_per_ne), F(noise_min_ne), F(flush_below)},
          {I(substeps_per_step)},
          0};
}

Part<SpinalCpgConfig> spinal_cpg_part() {
  using C = SpinalCpgConfig;
  return {"spinal_cpg",
          {F(frequency_hz), F(hip_amplitude), F(knee_amplitude), F(abduction_amplitude),
           F(amplitude_start), F(amplitude_mature), F(norepinephrine_base), F(norepinephrine_gain),
           F(stance_gain), F(swing_gain), F(max_steer), F(phase_offset_cycles[0]),
           F(phase_offset_cycles[1]), F(phase_offset_cycles[2]), F(phase_offset_cycles[3])},
          {I(maturation_steps)},
          0};
}

Part<VorSteeringConfig> vor_part() {
  using C = VorSteeringConfig;
  return {"vor",
          {F(gain), F(smoothing), F(max_output), F(dead_zone), F(min_upright), F(damping),
           F(min_cpg_weight)},
          {},
          0};
}

Part<PhototaxisPidConfig> phototaxis_part() {
  using C = PhototaxisPidConfig;
  return {"phototaxis",
          {F(min_brightness), F(setpoint_gain_deg), F(offset_dead_zone), F(kp), F(ki), F(kd),
           F(integral_limit), F(output_limit), F(smoothing)},
          {},
          0};
}

Part<LightMemoryConfig> light_memory_part() {
  using C = LightMemoryConfig;
  return {"light_memory",
          {F(min_brightness), F(hold_s), F(bearing_per_heading_rad)},
          {},
          0};
}
// clang-format on

#undef F
#undef I

template <class Visit>
void for_each_part(Visit visit) {
  visit(avoidance_part());
  visit(cerebellum_part());
  visit(gate_part());
  visit(freenove_cpg_part());
  visit(freenove_cpg_ik_part());
  visit(olive_part());
  visit(mogli_cpg_part());
  visit(decoder_part());
  visit(neuromodulators_part());
  visit(obstacle_part());
  visit(posture_part());
  visit(reward_part());
  visit(rstdp_part());
  visit(run_and_tumble_part());
  visit(encoder_part());
  visit(network_part());
  visit(spinal_cpg_part());
  visit(vor_part());
  visit(phototaxis_part());
  visit(light_memory_part());
}

// Every part of a BrainConfig, as BrainConfig::validate() checks them.
std::string brain_config_refusal(const BrainConfig& c) { return refusal(c); }

TEST(ConfigValidate, EveryPartsDefaultConfigValidates) {
  int parts = 0;
  for_each_part([&](const auto& part) {
    using Config = typename std::decay_t<decltype(part)>::Config;
    EXPECT_EQ(refusal(Config{}), "") << part.name;
    ++parts;
  });
  EXPECT_EQ(parts, 20);
  EXPECT_EQ(brain_config_refusal(BrainConfig{}), "");
}

// The Brain constructor validates before it builds anything: a bad field of any part, or of
// the brain's own, is an error naming it.
TEST(ConfigValidate, TheBrainConstructorRefusesAnOutOfRangeFieldNamingIt) {
  const auto refused = [](BrainConfig c) {
    try {
      Brain brain(c);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
      return std::string(e.what());
    }
    return std::string();
  };
  BrainConfig c;
  c.cerebellum.tau_apical = 0.0f;
  EXPECT_NE(refused(c).find("cerebellum.tau_apical = 0"), std::string::npos) << refused(c);
  c = BrainConfig{};
  c.body_mass_kg = -1.0f;
  EXPECT_NE(refused(c).find("brain.body_mass_kg"), std::string::npos) << refused(c);
  c = BrainConfig{};
  c.reward_baseline_rate = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(refused(c).find("brain.reward_baseline_rate = nan"), std::string::npos) << refused(c);
  c = BrainConfig{};
  c.cpg = static_cast<CpgKind>(7);
  EXPECT_NE(refused(c).find("brain.cpg"), std::string::npos) << refused(c);
  c = BrainConfig{};
  c.preset = "freenove-9000";
  EXPECT_NE(refused(c).find("freenove-9000"), std::string::npos) << refused(c);
  EXPECT_EQ(refused(BrainConfig{}), "");
}

TEST(ConfigValidate, TheValuesAblationsAndTestsSetPass) {
  for (const AblatableMechanism& mechanism : ablatable_mechanisms()) {
    BrainConfig config;
    disable_mechanism(config, mechanism.name);
    EXPECT_EQ(brain_config_refusal(config), "") << mechanism.name;
  }
  CerebellumConfig cerebellum;
  cerebellum.ltd_rate = cerebellum.ltp_rate = 0.0f;
  EXPECT_EQ(refusal(cerebellum), "");
  MogliCpgConfig mogli;
  mogli.coupling_current = 0.0f;
  EXPECT_EQ(refusal(mogli), "");
  FreenoveCpgConfig freenove;
  freenove.frequency_hz = 0.56f;
  freenove.speed = 0.5f;
  freenove.ik.round_like_kit = false;
  EXPECT_EQ(refusal(freenove), "");
  SpinalCpgConfig spinal;
  spinal.frequency_hz = 1.7f;
  spinal.phase_offset_cycles = SpinalCpgConfig::kWalkSequence;
  EXPECT_EQ(refusal(spinal), "");
  PostureReflexConfig posture;
  posture.min_steps_per_state = 200;
  posture.crossed_diagonal = false;
  EXPECT_EQ(refusal(posture), "");
  ObstacleReflexConfig obstacle;
  obstacle.turn_left = true;
  EXPECT_EQ(refusal(obstacle), "");
}

TEST(ConfigValidate, TheFieldTablesListEveryField) {
  // Every config holds only 4-byte floats and ints and lone bools (each padded to 4
  // bytes), so its size counts its fields: a field added without a table entry fails here.
  for_each_part([](const auto& part) {
    using Config = typename std::decay_t<decltype(part)>::Config;
    const std::size_t fields = part.floats.size() + part.ints.size() + part.bools;
    EXPECT_EQ(sizeof(Config), 4 * fields) << part.name << ": list the new field in its table";
  });
}

TEST(ConfigValidate, NaNInEveryFloatFieldIsRefusedNamingIt) {
  for_each_part([](const auto& part) {
    using Config = typename std::decay_t<decltype(part)>::Config;
    for (const auto& field : part.floats) {
      Config config;
      field.get(config) = kNaN;
      const std::string expected = std::string(part.name) + "." + field.name + " = nan: must ";
      EXPECT_TRUE(starts_with(refusal(config), expected))
          << "expected " << expected << "..., got: " << refusal(config);
    }
  });
}

TEST(ConfigValidate, MinusOneInEveryIntegerFieldIsRefusedNamingIt) {
  // Every integer field is a count, a period or a number of steps: none may be negative.
  for_each_part([](const auto& part) {
    using Config = typename std::decay_t<decltype(part)>::Config;
    for (const auto& field : part.ints) {
      Config config;
      field.get(config) = -1;
      const std::string expected = std::string(part.name) + "." + field.name + " = -1: must be >= ";
      EXPECT_TRUE(starts_with(refusal(config), expected))
          << "expected " << expected << "..., got: " << refusal(config);
    }
  });
}

// A configuration with one field changed, and the start of the message it must be refused with.
struct BadValue {
  std::string expected;
  std::function<std::string()> refused;
};
template <class Config>
BadValue bad_value(std::string expected, void (*change)(Config&)) {
  return {std::move(expected), [change] {
            Config config;
            change(config);
            return refusal(config);
          }};
}
#define BAD(Config, change, expected) bad_value<Config>(expected, [](Config& c) { c.change; })

TEST(ConfigValidate, EachKindOfRuleRefusesARepresentativeBadValue) {
  const std::vector<BadValue> cases = {
      BAD(AvoidanceMicrozoneConfig, tuning_width_m = 0,
          "avoidance.tuning_width_m = 0: must be > 0"),
      BAD(AvoidanceMicrozoneConfig, ltd_rate = 1.5f, "avoidance.ltd_rate = 1.5: must be in [0, 1]"),
      BAD(AvoidanceMicrozoneConfig, turn_gain = -0.5f, "avoidance.turn_gain = -0.5: must be >= 0"),
      BAD(AvoidanceMicrozoneConfig, first_centre_m = kInf,
          "avoidance.first_centre_m = inf: must be finite"),

      BAD(CerebellumConfig, tau_apical = 0, "cerebellum.tau_apical = 0: must be >= 1"),
      BAD(CerebellumConfig, tau_basal = 0.4f, "cerebellum.tau_basal = 0.4: must be >= 1"),
      BAD(CerebellumConfig, pf_probability = 1.5f,
          "cerebellum.pf_probability = 1.5: must be in [0, 1]"),
      BAD(CerebellumConfig, refractory_steps = -2,
          "cerebellum.refractory_steps = -2: must be >= 0"),
      BAD(CerebellumConfig, golgi_gain = -0.5f, "cerebellum.golgi_gain = -0.5: must be >= 0"),
      BAD(CerebellumConfig, granule_threshold_base = -kInf,
          "cerebellum.granule_threshold_base = -inf: must be finite"),
      BAD(CerebellumConfig, golgi_bias_min = 3,
          "cerebellum.golgi_bias_min = 3: must be <= cerebellum.golgi_bias_max (2)"),
      BAD(CerebellumConfig, weight_spread_lo = 2,
          "cerebellum.weight_spread_lo = 2: must be <= cerebellum.weight_spread_hi (1.5)"),
      BAD(CerebellumConfig, dcn_max = -2,
          "cerebellum.dcn_min = -1: must be <= cerebellum.dcn_max (-2)"),
      BAD(CerebellumConfig, p_max = 0, "cerebellum.p_max = 0: must be > 0"),
      BAD(CerebellumConfig, rebound_gain = kInf, "cerebellum.rebound_gain = inf: must be finite"),

      BAD(CompetenceGateConfig, ramp_steps = 0, "gate.ramp_steps = 0: must be >= 1"),
      BAD(CompetenceGateConfig, tracking_rate = 1.5f,
          "gate.tracking_rate = 1.5: must be in [0, 1]"),
      BAD(CompetenceGateConfig, cpg_weight_slope = -0.5f,
          "gate.cpg_weight_slope = -0.5: must be >= 0"),
      BAD(CompetenceGateConfig, cpg_weight_floor = 0.95f,
          "gate.cpg_weight_floor = 0.95: must be <= gate.cpg_weight_start (0.9)"),

      BAD(FreenoveCpgConfig, frequency_hz = -1, "freenove_cpg.frequency_hz = -1: must be >= 0"),
      BAD(FreenoveCpgConfig, max_steer = 1.5f, "freenove_cpg.max_steer = 1.5: must be in [0, 1]"),
      BAD(FreenoveCpgConfig, units.knee_rad = 0, "freenove_cpg.units.knee_rad = 0: must be > 0"),
      BAD(FreenoveCpgConfig, initial_phase_rad = kInf,
          "freenove_cpg.initial_phase_rad = inf: must be finite"),
      BAD(FreenoveCpgConfig, ik.l2_mm = 0, "freenove_cpg.ik.l2_mm = 0: must be > 0"),
      BAD(FreenoveIkConfig, l1_mm = -23, "freenove_cpg.ik.l1_mm = -23: must be >= 0"),
      BAD(FreenoveIkConfig, stand_left.y_mm = kInf,
          "freenove_cpg.ik.stand_left.y_mm = inf: must be finite"),

      BAD(InferiorOliveConfig, roll_scale = 0, "olive.roll_scale = 0: must be > 0"),
      BAD(InferiorOliveConfig, vor_rate = 1.5f, "olive.vor_rate = 1.5: must be in [0, 1]"),
      BAD(InferiorOliveConfig, roll_gain = -0.5f, "olive.roll_gain = -0.5: must be >= 0"),
      BAD(InferiorOliveConfig, danger_gain = kInf, "olive.danger_gain = inf: must be finite"),
      BAD(InferiorOliveConfig, balance_period = -50, "olive.balance_period = -50: must be >= 0"),
      BAD(InferiorOliveConfig, forward_model_phase = 50,
          "olive.forward_model_phase = 50: must be < olive.forward_model_period (50)"),
      BAD(InferiorOliveConfig, forward_gain_min = 1,
          "olive.forward_gain_min = 1: must be <= olive.forward_gain_max (0.5)"),
      BAD(InferiorOliveConfig, heading_gain_init = 0.2f,
          "olive.heading_gain_init = 0.2: must be <= olive.heading_gain_max (0.1)"),
      BAD(InferiorOliveConfig, collision_m = 0.5f,
          "olive.collision_m = 0.5: must be <= olive.danger_m (0.3)"),

      BAD(MogliCpgConfig, substep_ms = 0, "mogli_cpg.substep_ms = 0: must be > 0"),
      BAD(MogliCpgConfig, max_substeps_per_step = 0,
          "mogli_cpg.max_substeps_per_step = 0: must be >= 1"),
      BAD(MogliCpgConfig, learning_rate = 1.5f, "mogli_cpg.learning_rate = 1.5: must be in [0, 1]"),
      BAD(MogliCpgConfig, joint_factor[1] = -1, "mogli_cpg.joint_factor[1] = -1: must be >= 0"),
      BAD(MogliCpgConfig, diagonal_coupling = kInf,
          "mogli_cpg.diagonal_coupling = inf: must be finite"),
      BAD(MogliCpgConfig, neuron.c = 40,
          "mogli_cpg.neuron.c = 40: must be < mogli_cpg.spike_peak_mv (30)"),
      BAD(MogliCpgConfig, weight_min = 20,
          "mogli_cpg.weight_min = 20: must be <= mogli_cpg.weight_max (15)"),
      BAD(MogliCpgConfig, min_clock = 5,
          "mogli_cpg.min_clock = 5: must be <= mogli_cpg.max_clock (4)"),

      BAD(MotorDecoderConfig, rate_smoothing = 1.5f,
          "decoder.rate_smoothing = 1.5: must be in [0, 1]"),
      BAD(MotorDecoderConfig, gain = -2, "decoder.gain = -2: must be >= 0"),
      BAD(MotorDecoderConfig, weight_limit = 0, "decoder.weight_limit = 0: must be > 0"),

      BAD(NeuromodulatorConfig, reward_scale = 0, "neuromodulators.reward_scale = 0: must be > 0"),
      BAD(NeuromodulatorConfig, arousal_smoothing = -0.1f,
          "neuromodulators.arousal_smoothing = -0.1: must be in [0, 1]"),

      BAD(ObstacleReflexConfig, slow_below_m = 0, "obstacle.slow_below_m = 0: must be > 0"),
      BAD(ObstacleReflexConfig, reverse_speed = 1.5f,
          "obstacle.reverse_speed = 1.5: must be in [0, 1]"),
      BAD(ObstacleReflexConfig, turn_gain = -0.4f, "obstacle.turn_gain = -0.4: must be >= 0"),
      BAD(ObstacleReflexConfig, stop_below_m = 0.5f,
          "obstacle.stop_below_m = 0.5: must be <= obstacle.slow_below_m (0.3)"),

      BAD(PostureReflexConfig, reference_mass_kg = 0, "posture.reference_mass_kg = 0: must be > 0"),
      BAD(PostureReflexConfig, standing_from = 1.5f,
          "posture.standing_from = 1.5: must be in [-1, 1]"),
      BAD(PostureReflexConfig, rolling_steps = -80, "posture.rolling_steps = -80: must be >= 0"),
      BAD(PostureReflexConfig, tlr_gain = -1, "posture.tlr_gain = -1: must be >= 0"),
      BAD(PostureReflexConfig, kick_amplitude = kInf,
          "posture.kick_amplitude = inf: must be finite"),
      BAD(PostureReflexConfig, prone_below = 0.9f,
          "posture.prone_below = 0.9: must be <= posture.crouch_below (0.7)"),
      BAD(PostureReflexConfig, fade_start_steps = 600000,
          "posture.fade_start_steps = 600000: must be <= posture.fade_end_steps (500000)"),

      BAD(RewardConfig, stable_bonus_above = 1.5f,
          "reward.stable_bonus_above = 1.5: must be in [0, 1]"),
      BAD(RewardConfig, progress_gain = -15, "reward.progress_gain = -15: must be >= 0"),
      BAD(RewardConfig, recovery_gain = kInf, "reward.recovery_gain = inf: must be finite"),
      BAD(RewardConfig, unstable_penalty_below = 0.95f,
          "reward.unstable_penalty_below = 0.95: must be <= reward.stable_bonus_above (0.9)"),

      BAD(RStdpConfig, base_rate = 1.5f, "rstdp.base_rate = 1.5: must be in [0, 1]"),
      BAD(RStdpConfig, eligibility_clip = -1, "rstdp.eligibility_clip = -1: must be >= 0"),

      BAD(RunAndTumbleConfig, run_steps = 0, "run_and_tumble.run_steps = 0: must be >= 1"),
      BAD(RunAndTumbleConfig, run_growth = 0.5f, "run_and_tumble.run_growth = 0.5: must be >= 1"),
      BAD(RunAndTumbleConfig, run_growth = 1e30f,
          "run_and_tumble.run_growth = 1e+30: must keep run_growth x max_run_steps within an int"),
      BAD(RunAndTumbleConfig, tumble_gain = -0.5f,
          "run_and_tumble.tumble_gain = -0.5: must be >= 0"),
      BAD(RunAndTumbleConfig, max_run_steps = 20,
          "run_and_tumble.run_steps = 40: must be <= run_and_tumble.max_run_steps (20)"),

      BAD(SensorEncoderConfig, current_per_unit = -2,
          "encoder.current_per_unit = -2: must be >= 0"),
      BAD(SensorEncoderConfig, vision_boost_gain = kInf,
          "encoder.vision_boost_gain = inf: must be finite"),

      BAD(SpikingNetworkConfig, substeps_per_step = 0,
          "network.substeps_per_step = 0: must be >= 1"),
      BAD(SpikingNetworkConfig, trace_decay = 1.5f, "network.trace_decay = 1.5: must be in [0, 1]"),
      BAD(SpikingNetworkConfig, noise_per_ne = -0.1f, "network.noise_per_ne = -0.1: must be >= 0"),

      BAD(SpinalCpgConfig, hip_amplitude = -0.6f, "spinal_cpg.hip_amplitude = -0.6: must be >= 0"),
      BAD(SpinalCpgConfig, max_steer = 2, "spinal_cpg.max_steer = 2: must be in [0, 1]"),
      BAD(SpinalCpgConfig, phase_offset_cycles[2] = kInf,
          "spinal_cpg.phase_offset_cycles[2] = inf: must be finite"),

      BAD(VorSteeringConfig, min_cpg_weight = 0, "vor.min_cpg_weight = 0: must be > 0"),
      BAD(VorSteeringConfig, smoothing = 1.5f, "vor.smoothing = 1.5: must be in [0, 1]"),
      BAD(VorSteeringConfig, damping = -0.5f, "vor.damping = -0.5: must be >= 0"),

      BAD(PhototaxisPidConfig, kp = -0.08f, "phototaxis.kp = -0.08: must be >= 0"),
      BAD(PhototaxisPidConfig, smoothing = 1.5f, "phototaxis.smoothing = 1.5: must be in [0, 1]"),
      BAD(PhototaxisPidConfig, ki = kInf, "phototaxis.ki = inf: must be finite"),

      BAD(LightMemoryConfig, hold_s = -1, "light_memory.hold_s = -1: must be >= 0"),
      BAD(LightMemoryConfig, bearing_per_heading_rad = kInf,
          "light_memory.bearing_per_heading_rad = inf: must be finite"),
  };
  for (const BadValue& bad : cases) EXPECT_EQ(bad.refused(), bad.expected);
}
#undef BAD

// The helper itself.

std::string check_message(const std::function<void(ConfigCheck&)>& rule) {
  ConfigCheck check("part");
  try {
    rule(check);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    return e.what();
  }
  return "";
}

TEST(ConfigCheck, NaNFailsEveryCheck) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.finite("x", nan); }),
            "part.x = nan: must be finite");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.positive("x", nan); }),
            "part.x = nan: must be > 0");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.non_negative("x", nan); }),
            "part.x = nan: must be >= 0");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.finite_non_negative("x", nan); }),
            "part.x = nan: must be >= 0");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.not_below("x", nan, 1); }),
            "part.x = nan: must be >= 1");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.in_range("x", nan, 0, 1); }),
            "part.x = nan: must be in [0, 1]");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.not_above("x", nan, "y", 1); }),
            "part.x = nan: must be <= part.y (1)");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.not_above("x", 0, "y", nan); }),
            "part.x = 0: must be <= part.y (nan)");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.below("x", 0, "y", nan); }),
            "part.x = 0: must be < part.y (nan)");
}

TEST(ConfigCheck, BoundsAreAsNamed) {
  const double inf = std::numeric_limits<double>::infinity();
  // Passing checks chain and throw nothing.
  EXPECT_EQ(check_message([&](ConfigCheck& c) {
              c.positive("a", 1e-30)
                  .positive("a", inf)
                  .non_negative("b", 0)
                  .non_negative("b", inf)
                  .finite_non_negative("b", 0)
                  .not_below("c", 1, 1)
                  .in_range("d", 0, 0, 1)
                  .in_range("d", 1, 0, 1)
                  .at_least("e", 1, 1)
                  .not_above("f", 2, "g", 2)
                  .below("f", 1, "g", 2)
                  .finite("h", -1e30)
                  .require(true, "i", 0, "hold");
            }),
            "");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.positive("a", 0); }), "part.a = 0: must be > 0");
  // A threshold of +inf is "never" (non_negative passes it); a gain must be finite.
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.finite_non_negative("g", inf); }),
            "part.g = inf: must be finite");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.finite_non_negative("g", -1); }),
            "part.g = -1: must be >= 0");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.non_negative("b", -1e-30); }),
            "part.b = -1e-30: must be >= 0");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.in_range("d", 1.5, 0, 1); }),
            "part.d = 1.5: must be in [0, 1]");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.in_range("d", inf, 0, 1); }),
            "part.d = inf: must be in [0, 1]");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.in_range("d", -1.5, -1, 1); }),
            "part.d = -1.5: must be in [-1, 1]");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.at_least("e", 0, 1); }),
            "part.e = 0: must be >= 1");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.at_least("e", -3000000000LL, 0); }),
            "part.e = -3000000000: must be >= 0");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.below("f", 2, "g", 2); }),
            "part.f = 2: must be < part.g (2)");
  EXPECT_EQ(check_message([&](ConfigCheck& c) { c.finite("h", -inf); }),
            "part.h = -inf: must be finite");
  EXPECT_EQ(check_message([](ConfigCheck& c) { c.require(false, "i", 3, "be odd and even"); }),
            "part.i = 3: must be odd and even");
  // The first failing check is the one reported.
  EXPECT_EQ(
      check_message([](ConfigCheck& c) { c.positive("a", 1).positive("b", 0).positive("c", 0); }),
      "part.b = 0: must be > 0");
}

TEST(ConfigCheck, ValuesPrintCompactly) {
  EXPECT_EQ(config_value_text(0), "0");
  EXPECT_EQ(config_value_text(0.5), "0.5");
  EXPECT_EQ(config_value_text(80), "80");
  EXPECT_EQ(config_value_text(600000), "600000");  // not 6e+05
  EXPECT_EQ(config_value_text(-65), "-65");
  EXPECT_EQ(config_value_text(0.1f), "0.1");  // a float field reads as written
  EXPECT_EQ(config_value_text(0.95f), "0.95");
  EXPECT_EQ(config_value_text(1e-12f), "1e-12");
  EXPECT_EQ(config_value_text(0.1), "0.1");
  EXPECT_EQ(config_value_text(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(config_value_text(1e300), "1e+300");
  EXPECT_EQ(config_value_text(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(config_value_text(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(config_value_text(std::numeric_limits<double>::infinity()), "inf");
}

}  // namespace
}  // namespace flocke
