// The motor readout and its learning.
#include "core/motor_decoder.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {

// Column i holds read cell i's weight onto every actuator: the readout adds 12-float columns
// and the learning rule updates them, both in fixed-size vector steps.
using Weights = Eigen::Map<Eigen::Matrix<float, kMotorCount, Eigen::Dynamic>>;
using Column = Eigen::Matrix<float, kMotorCount, 1>;

}  // namespace

MotorDecoder::MotorDecoder(const MotorDecoderConfig& config, const Topology& topology)
    : config_(config),
      front_{0, topology.range(Population::kGranule).end()},
      hidden_(topology.range(Population::kMotorHidden)) {
  const int cells = front_.size + hidden_.size;
  state_.rate = Eigen::ArrayXf::Zero(cells);
  state_.mean_rate = Eigen::ArrayXf::Zero(cells);
  state_.activity = Eigen::ArrayXf::Zero(cells);
  state_.weight = Eigen::ArrayXf::Zero(static_cast<Eigen::Index>(kMotorCount) * cells);
  const int reward_cells = topology.range(Population::kMossyFibre).size;
  state_.reward_weight =
      Eigen::ArrayXf::Zero(static_cast<Eigen::Index>(kMotorCount) * reward_cells);
  state_.eligibility = Eigen::ArrayXf::Zero(state_.reward_weight.size());
}

void MotorDecoder::decode(const float* spikes, int substeps, JointArray& actor, Random& random,
                          bool explore) {
  auto& s = state_;
  const float per_substep = 1.0f / static_cast<float>(std::max(1, substeps));
  const float k = config_.rate_smoothing;
  const Eigen::Map<const Eigen::ArrayXf> front(spikes + front_.begin, front_.size);
  const Eigen::Map<const Eigen::ArrayXf> hidden(spikes + hidden_.begin, hidden_.size);
  s.rate.head(front_.size) += k * (front * per_substep - s.rate.head(front_.size));
  s.rate.tail(hidden_.size) += k * (hidden * per_substep - s.rate.tail(hidden_.size));
  s.mean_rate += config_.mean_smoothing * (s.rate - s.mean_rate);
  s.activity = s.rate - s.mean_rate;

  const Weights w(s.weight.data(), kMotorCount, s.rate.size());
  // Column by column, in fixed-size steps (Eigen's dynamic GEMV was twice as slow here).
  Column readout = Column::Zero(), learnt = Column::Zero();
  for (Eigen::Index i = 0; i < w.cols(); ++i) readout += s.activity[i] * w.col(i);
  // What V learnt drives whether or not it still learns (a loaded brain under
  // --without r-stdp keeps its learnt stroke).
  const Weights v(s.reward_weight.data(), kMotorCount, s.reward_weight.size() / kMotorCount);
  for (Eigen::Index i = 0; i < v.cols(); ++i) learnt += s.activity[i] * v.col(i);
  // Ornstein-Uhlenbeck: correlated over a fraction of a stride, so it changes a step. With
  // no reward learning, or no speed to reward it, there is no noise.
  if (config_.reward_rate > 0.0f && explore) {
    const float k = config_.exploration_smoothing;
    const float kick = config_.exploration_sd * std::sqrt(k * (2.0f - k));
    for (float& noise : s.exploration) noise += -k * noise + kick * random.normal();
  } else {
    s.exploration.fill(0.0f);
  }
  s.activity_norm2 = s.activity.matrix().squaredNorm();
  for (int j = 0; j < kMotorCount; ++j) {
    s.readout[j] = readout[j] + s.bias[j];
    actor[j] =
        std::clamp(config_.gain * (s.readout[j] + learnt[j] + s.exploration[j]), -1.0f, 1.0f);
  }
}

void MotorDecoder::learn_from_gait(float forward_velocity_m_s, float upright) {
  auto& s = state_;
  if (config_.reward_rate <= 0.0f || !std::isfinite(forward_velocity_m_s) ||
      !std::isfinite(upright))
    return;
  const float reward = std::clamp(forward_velocity_m_s, -kMaxGaitSpeedM_s, kMaxGaitSpeedM_s) +
                       config_.upright_weight * std::clamp(upright, 0.0f, 1.0f);
  if (!s.gait_reward_primed) {
    s.gait_reward_baseline = reward;
    s.gait_reward_primed = 1;
  }
  const float advantage = reward - s.gait_reward_baseline;
  s.gait_reward_baseline += config_.reward_baseline_rate * advantage;
  const Eigen::Index cells = s.reward_weight.size() / kMotorCount;
  const float step =
      config_.reward_rate * advantage / (1.0f + s.activity.head(cells).matrix().squaredNorm());
  const float k = config_.eligibility_smoothing;
  const float limit = config_.weight_limit;
  const Column noise = Eigen::Map<const Column>(s.exploration.data());
  Weights e(s.eligibility.data(), kMotorCount, cells);
  Weights v(s.reward_weight.data(), kMotorCount, cells);
  for (Eigen::Index i = 0; i < e.cols(); ++i) {
    e.col(i) += k * (s.activity[i] * noise - e.col(i));
    v.col(i) = (v.col(i) + step * e.col(i)).cwiseMax(-limit).cwiseMin(limit);
  }
}

int MotorDecoder::learn(const JointArray& teacher, const JointArray& teacher_gain,
                        float imitation_share) {
  auto& s = state_;
  const float imitation =
      config_.imitation_rate *
      std::max(config_.imitation_floor, std::clamp(imitation_share, 0.0f, 1.0f));
  if (imitation <= 0.0f) return 0;
  // Normalised LMS: the step is a fixed fraction of the error whatever the rates' size.
  const float step = imitation / (1.0f + s.activity_norm2);
  // The bias learns the command's slow mean only: a fast bias would copy the teacher one
  // step late and pass for a readout.
  const float bias_step = imitation * config_.mean_smoothing;
  const float limit = config_.weight_limit;
  Column error;  // of the pattern, weighted by how much of it the brainstem let through
  int changed = 0;
  for (int j = 0; j < kMotorCount; ++j) {
    const float g = std::clamp(teacher_gain[j], 0.0f, 1.0f);
    error[j] = g * (teacher[j] - g * s.readout[j]);
    if (!std::isfinite(error[j])) error[j] = 0.0f;  // never let one bad step poison W
    if (error[j] != 0.0f) ++changed;
    s.bias[j] = std::clamp(s.bias[j] + bias_step * error[j], -limit, limit);
  }
  if (changed == 0 || !std::isfinite(step)) return 0;
  const Column scaled = step * error;
  Weights w(s.weight.data(), kMotorCount, s.rate.size());
  for (Eigen::Index i = 0; i < w.cols(); ++i) {
    const float a = s.activity[i];
    if (a == 0.0f) continue;
    w.col(i) = (w.col(i) + a * scaled).cwiseMax(-limit).cwiseMin(limit);
  }
  return changed;
}

void MotorDecoderConfig::validate() const {
  ConfigCheck("decoder")
      .in_range("rate_smoothing", rate_smoothing, 0, 1)
      .in_range("mean_smoothing", mean_smoothing, 0, 1)
      .finite_non_negative("gain", gain)
      .in_range("imitation_rate", imitation_rate, 0, 1)  // normalised LMS diverges at 2
      .in_range("imitation_floor", imitation_floor, 0, 1)
      .positive("weight_limit", weight_limit)
      .finite_non_negative("reward_rate", reward_rate)
      .finite_non_negative("exploration_sd", exploration_sd)
      .in_range("exploration_smoothing", exploration_smoothing, 0, 1)
      .in_range("eligibility_smoothing", eligibility_smoothing, 0, 1)
      .finite_non_negative("upright_weight", upright_weight)
      .in_range("reward_baseline_rate", reward_baseline_rate, 0, 1);
}

}  // namespace flocke
