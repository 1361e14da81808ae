// The brain: one control step from Sensors to MotorCommand (DESIGN.md "The brain's
// step"), composed of the SNN, decoder, cerebellum, CPG, reflexes, steering, gate,
// reward, neuromodulators and R-STDP. A value type with preallocated state: step()
// allocates nothing, and everything random comes from its one seeded generator.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "core/avoidance_microzone.h"
#include "core/body_conventions.h"
#include "core/cerebellum.h"
#include "core/competence_gate.h"
#include "core/cpg_drive.h"
#include "core/freenove_cpg.h"
#include "core/inferior_olive.h"
#include "core/mogli_cpg.h"
#include "core/motor_decoder.h"
#include "core/neuromodulators.h"
#include "core/obstacle_reflex.h"
#include "core/posture_reflexes.h"
#include "core/random.h"
#include "core/reward.h"
#include "core/reward_modulated_stdp.h"
#include "core/run_and_tumble.h"
#include "core/sensor_encoder.h"
#include "core/sensor_guard.h"
#include "core/spiking_network.h"
#include "core/spinal_cpg.h"
#include "core/steering.h"
#include "core/task_error.h"
#include "core/topology.h"

namespace flocke {

enum class CpgKind : int { kSine = 0, kFreenove = 1, kMogli = 2 };
std::string_view cpg_kind_name(CpgKind kind);
// Throws Error(kInvalidArgument) naming the known kinds.
CpgKind cpg_kind_from_name(std::string_view name);

struct BrainConfig {
  std::string preset = "freenove-560";
  std::uint64_t seed = 1;
  CpgKind cpg = CpgKind::kSine;
  BlendMode blend = BlendMode::kAdditive;
  // The body's (models/brain_defaults.h sets them per body): the posture reflexes scale
  // with its mass, the olive's low-height error with its standing height.
  float body_mass_kg = kFreenoveMassKg;
  float standing_height_m = kFreenoveStandingHeightM;
  float tonic_current = 0.02f;         // on granule and motor-hidden cells
  float purkinje_drive = 1.0f;         // SNN PkC current per unit of Purkinje soma voltage
  float nuclear_drive = 1.0f;          // SNN DCN current per unit of DCN output
  float golgi_inhibition = 0.5f;       // GrC current per unit of Golgi threshold above base
  float reward_baseline_rate = 0.01f;  // R-STDP learns from reward minus its running mean
  float obstacle_brake_max = 0.7f;     // DCN rebound x obstacle CF brakes the CPG (§6)
  float obstacle_brake_gain = 3.0f;
  // The CPG alone drives the motors (the seed's CPG-only arm, `--without network`): its
  // weight is held at 1 and its amplitude matures on its own clock instead of with
  // competence. The network still runs and learns; the ablation also silences it.
  bool cpg_only = false;

  SpikingNetworkConfig network;
  RStdpConfig rstdp;
  SensorEncoderConfig encoder;
  MotorDecoderConfig decoder;
  CerebellumConfig cerebellum;
  InferiorOliveConfig olive;
  CompetenceGateConfig gate;
  NeuromodulatorConfig neuromodulators;
  RewardConfig reward;
  SpinalCpgConfig spinal_cpg;
  FreenoveCpgConfig freenove_cpg;
  MogliCpgConfig mogli_cpg;
  PostureReflexConfig posture;
  ObstacleReflexConfig obstacle;
  AvoidanceMicrozoneConfig avoidance;
  VorSteeringConfig vor;
  PhototaxisPidConfig phototaxis;
  LightMemoryConfig light_memory;
  RunAndTumbleConfig run_and_tumble;

  // Every field of the brain's and of each part's configuration in its allowed range, else
  // Error(kInvalidArgument) naming the field ("cerebellum.tau_apical = 0: must be >= 1");
  // an unknown preset too. The Brain constructor calls it, before any part is built.
  void validate() const;
};

// Counted by the system (decision 10).
struct BrainCounters {
  std::uint64_t session_count = 0;
  std::uint64_t total_steps = 0;
  std::uint64_t session_steps = 0;
};

// What the last step did, for metrics and telemetry.
struct BrainStepReport {
  int missing_readings = 0;  // sensor readings that were not usable numbers (SensorGuard)
  float reward = 0.0f;
  float modulation_reward = 0.0f;  // reward minus its baseline, as R-STDP saw it
  float prediction_error = 0.0f;
  float task_error = 0.0f;
  float competence = 0.0f;
  float cpg_weight = 0.0f;
  float dopamine = 0.0f;
  float norepinephrine = 0.0f;
  float acetylcholine = 0.0f;
  float serotonin = 0.0f;
  float firing_fraction = 0.0f;  // last substep, MF/OUT/GrC/GoC/MH (network_firing_fraction)
  float mean_abs_correction = 0.0f;
  float steer = 0.0f;
  float avoidance_turn = 0.0f;  // learnt obstacle turn (magnitude), part of steer
  float gait_amplitude = 1.0f;  // obstacle and DCN inhibition of the CPG
  // The actor's part of the command, mean over the joints of |(1 - w) * actor|, and the
  // command's size, mean |u|: their ratio is the actor's share of the command.
  float mean_abs_actor_part = 0.0f;
  float mean_abs_command = 0.0f;
  int synapses_changed = 0;
};

// The brain's mutable bookkeeping beyond its parts.
struct BrainLoopState {
  MotorCommand previous_command{};
  float previous_steer = 0.0f;
  float previous_task_error = 0.0f;
  float reward_baseline = 0.0f;
  std::int32_t reward_baseline_primed = 0;
};

class Brain {
 public:
  // A fresh brain: the topology and every random initial value come from config.seed.
  explicit Brain(const BrainConfig& config);
  // A brain on a given topology (restoring a saved one); `random` continues from there.
  Brain(const BrainConfig& config, Topology topology, Random random);

  // One control step, as its pipeline of stages (brainstem, network, cerebellum, motor,
  // learning, report). A reading that is not a finite number is missing (SensorGuard),
  // counted in report().missing_readings. Allocates nothing.
  void step(const Sensors& sensors, MotorCommand& command);

  // Session bookkeeping: a new session restarts session_steps; ending one counts it.
  void begin_session();
  void end_session();
  // After a reset of the body (fall recovery, wall hit): episode state of the
  // cerebellum, olive and reflexes is cleared; learnt state is kept.
  void reset_episode();

  const BrainConfig& config() const { return config_; }
  const BrainCounters& counters() const { return counters_; }
  BrainCounters& mutable_counters() { return counters_; }
  const BrainStepReport& report() const { return report_; }
  float cpg_phase_rad() const;
  // Spiking fraction of the last substep over MF, OUT, GrC, GoC and MH.
  float network_firing_fraction() const;

  // The parts, for persistence, tests and telemetry.
  SpikingNetwork& network() { return network_; }
  const SpikingNetwork& network() const { return network_; }
  Random& random() { return random_; }
  const Random& random() const { return random_; }
  Cerebellum& cerebellum() { return cerebellum_; }
  const Cerebellum& cerebellum() const { return cerebellum_; }
  InferiorOlive& olive() { return olive_; }
  const InferiorOlive& olive() const { return olive_; }
  CompetenceGate& gate() { return gate_; }
  const CompetenceGate& gate() const { return gate_; }
  Neuromodulators& neuromodulators() { return neuromodulators_; }
  const Neuromodulators& neuromodulators() const { return neuromodulators_; }
  MotorDecoder& decoder() { return decoder_; }
  const MotorDecoder& decoder() const { return decoder_; }
  RewardFunction& reward_function() { return reward_; }
  BallTaskError& task_error() { return task_error_; }
  SpinalCpg& spinal_cpg() { return spinal_cpg_; }
  const SpinalCpg& spinal_cpg() const { return spinal_cpg_; }
  FreenoveCpg& freenove_cpg() { return freenove_cpg_; }
  const FreenoveCpg& freenove_cpg() const { return freenove_cpg_; }
  MogliCpg& mogli_cpg() { return mogli_cpg_; }
  const MogliCpg& mogli_cpg() const { return mogli_cpg_; }
  PostureReflexes& posture() { return posture_; }
  AvoidanceMicrozone& avoidance() { return avoidance_; }
  const AvoidanceMicrozone& avoidance() const { return avoidance_; }
  VorSteering& vor() { return vor_; }
  PhototaxisPid& phototaxis() { return phototaxis_; }
  LightMemory& light_memory() { return light_memory_; }
  RunAndTumble& run_and_tumble() { return run_and_tumble_; }
  SensorGuard& sensor_guard() { return sensor_guard_; }
  const SensorGuard& sensor_guard() const { return sensor_guard_; }
  BrainLoopState& loop_state() { return loop_; }
  const JointArray& actor() const { return actor_; }
  const JointArray& cpg_output() const { return cpg_output_; }

 private:
  Brain(const BrainConfig& config, std::pair<Topology, Random>&& seeded);
  // What the stages of a step hand on.
  struct BrainstemOutput {
    ObstacleResponse obstacle;
    float steer = 0.0f;           // > 0 turns left
    float avoidance_turn = 0.0f;  // the learnt obstacle turn's magnitude, part of steer
  };
  struct MotorOutput {
    float cpg_weight = 0.0f;
    float gait_amplitude = 1.0f;
    float mean_abs_actor_part = 0.0f;
    float mean_abs_command = 0.0f;
  };
  struct LearningOutput {
    float reward = 0.0f;
    float modulation_reward = 0.0f;
    float prediction_error = 0.0f;
    float task_error = 0.0f;
    int synapses_changed = 0;
  };

  // The stages of step(), in order.
  BrainstemOutput step_brainstem(const Sensors& sensors);
  void step_network(const Sensors& sensors);
  void step_cerebellum(const Sensors& sensors, std::uint64_t step_index);
  MotorOutput step_motor(const Sensors& sensors, const BrainstemOutput& brainstem,
                         MotorCommand& command);
  LearningOutput step_learning(const Sensors& sensors);
  void write_report(const BrainstemOutput& brainstem, const MotorOutput& motor,
                    const LearningOutput& learning);

  float steering_command(const Sensors& sensors);
  void drive_network(const Sensors& sensors);
  float gait_amplitude(float obstacle_amplitude) const;
  void step_cpg(const CpgDrive& drive, float dt_s);
  void cpg_brainstem_gain(const CpgDrive& drive, JointArray& gain) const;

  BrainConfig config_;
  Random random_;
  SpikingNetwork network_;
  MotorDecoder decoder_;
  Cerebellum cerebellum_;
  InferiorOlive olive_;
  CompetenceGate gate_;
  Neuromodulators neuromodulators_;
  RewardFunction reward_;
  BallTaskError task_error_;
  SpinalCpg spinal_cpg_;
  FreenoveCpg freenove_cpg_;
  MogliCpg mogli_cpg_;
  PostureReflexes posture_;
  ObstacleReflex obstacle_;
  AvoidanceMicrozone avoidance_;
  VorSteering vor_;
  PhototaxisPid phototaxis_;
  LightMemory light_memory_;
  RunAndTumble run_and_tumble_;
  SensorGuard sensor_guard_;

  BrainCounters counters_;
  BrainLoopState loop_;
  BrainStepReport report_;

  // Scratch, sized once.
  Sensors sensors_{};  // this step's readings as admitted by the sensor guard
  InputChannels channels_{};
  JointArray actor_{}, cpg_output_{}, reflex_{};
  // The brainstem's scaling of the gait this step (steering, inhibition).
  JointArray brainstem_gain_{};
  bool gait_runs_free_ = true;  // this step: no brake, back-off or sharp turn on the gait
};

}  // namespace flocke
