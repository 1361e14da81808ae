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
}

void MotorDecoder::decode(const float* spikes, int substeps, JointArray& actor) {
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
  Column readout = Column::Zero();
  for (Eigen::Index i = 0; i < w.cols(); ++i) readout += s.activity[i] * w.col(i);
  for (int j = 0; j < kMotorCount; ++j) {
    s.readout[j] = readout[j] + s.bias[j];
    actor[j] = std::clamp(config_.gain * s.readout[j], -1.0f, 1.0f);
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
  const float step = imitation / (1.0f + s.activity.matrix().squaredNorm());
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
      .positive("weight_limit", weight_limit);
}

}  // namespace flocke
