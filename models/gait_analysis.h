// Gait quality from a run's joint traces (reference section 11): left/right and diagonal
// hip correlations, spectral entropy, fundamental energy, periodicity deviation, joint
// variance and diagonal asymmetry. Spectra by FFTW.
#pragma once

#include <vector>

#include "core/body_conventions.h"

namespace flocke {

struct GaitMetrics {
  double lr_correlation = 0.0;         // Pearson of hip pitch, FL-FR and RL-RR averaged
  double diagonal_correlation = 0.0;   // FL-RR and FR-RL averaged
  double spectral_entropy_bits = 0.0;  // entropy of each joint's normalised power spectrum, mean
  double fundamental_energy = 0.0;     // share of power at the gait frequency (+-1 bin), mean
  double gait_frequency_hz = 0.0;      // the FL hip's strongest frequency
  double periodicity_deviation = 0.0;  // coefficient of variation of FL hip cycle periods
  double joint_variance = 0.0;         // mean variance of the joint traces, rad^2
  double diagonal_asymmetry = 0.0;     // mean |q_FL - q_RR| + |q_FR - q_RL| over joints, rad
  int cycles = 0;                      // FL hip cycles found
};

// A span of control steps, [from_step, to_step).
struct GaitWindow {
  long from_step = 0;
  long to_step = 0;
};

// `joints` holds one JointArray of anatomical joint angles per control step of `dt_s`.
// Needs at least 64 steps; returns zeros below that.
GaitMetrics analyze_gait(const std::vector<JointArray>& joints, double dt_s);

}  // namespace flocke
