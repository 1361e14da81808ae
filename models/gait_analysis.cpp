// Gait analysis.
#include "models/gait_analysis.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace flocke {
namespace {

std::vector<double> column(const std::vector<JointArray>& joints, int j) {
  std::vector<double> x(joints.size());
  for (std::size_t t = 0; t < joints.size(); ++t) x[t] = joints[t][j];
  return x;
}

double mean(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return x.empty() ? 0.0 : sum / static_cast<double>(x.size());
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = mean(x), my = mean(y);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0.0 && syy > 0.0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

// One-sided power spectrum without the DC bin.
class PowerSpectrum {
 public:
  explicit PowerSpectrum(std::size_t n)
      : n_(n),
        input_(fftw_alloc_real(n)),
        output_(fftw_alloc_complex(n / 2 + 1)),
        plan_(fftw_plan_dft_r2c_1d(static_cast<int>(n), input_.get(), output_.get(),
                                   FFTW_ESTIMATE)) {}
  ~PowerSpectrum() { fftw_destroy_plan(plan_); }
  PowerSpectrum(const PowerSpectrum&) = delete;
  PowerSpectrum& operator=(const PowerSpectrum&) = delete;

  std::vector<double> of(const std::vector<double>& x) {
    const double m = mean(x);
    for (std::size_t i = 0; i < n_; ++i) input_.get()[i] = x[i] - m;
    fftw_execute(plan_);
    std::vector<double> power(n_ / 2);
    for (std::size_t k = 1; k <= n_ / 2; ++k) {
      const double re = output_.get()[k][0], im = output_.get()[k][1];
      power[k - 1] = re * re + im * im;  // bin k - 1 is frequency k / (n dt)
    }
    return power;
  }

 private:
  struct Free {
    void operator()(void* p) const { fftw_free(p); }
  };
  std::size_t n_;
  std::unique_ptr<double, Free> input_;
  std::unique_ptr<fftw_complex, Free> output_;
  fftw_plan plan_;
};

}  // namespace

GaitMetrics analyze_gait(const std::vector<JointArray>& joints, double dt_s) {
  GaitMetrics g;
  const std::size_t n = joints.size();
  if (n < 64 || dt_s <= 0.0) return g;

  const auto hip = [&](int leg) { return column(joints, joint_index(leg, kPitch)); };
  const auto fl = hip(kFrontLeft), fr = hip(kFrontRight), rl = hip(kRearLeft), rr = hip(kRearRight);
  g.lr_correlation = 0.5 * (pearson(fl, fr) + pearson(rl, rr));
  g.diagonal_correlation = 0.5 * (pearson(fl, rr) + pearson(fr, rl));

  PowerSpectrum spectrum(n);
  const auto fl_power = spectrum.of(fl);
  const std::size_t peak = static_cast<std::size_t>(
      std::max_element(fl_power.begin(), fl_power.end()) - fl_power.begin());
  g.gait_frequency_hz = static_cast<double>(peak + 1) / (static_cast<double>(n) * dt_s);

  double entropy_sum = 0.0, fundamental_sum = 0.0, variance_sum = 0.0;
  for (int j = 0; j < kMotorCount; ++j) {
    const auto x = column(joints, j);
    const auto power = spectrum.of(x);
    double total = 0.0;
    for (double p : power) total += p;
    if (total > 0.0) {
      double entropy = 0.0;
      for (double p : power) {
        if (p > 0.0) entropy -= (p / total) * std::log2(p / total);
      }
      entropy_sum += entropy;
      double at_gait = 0.0;
      for (std::size_t k = peak > 0 ? peak - 1 : 0; k <= std::min(peak + 1, power.size() - 1); ++k)
        at_gait += power[k];
      fundamental_sum += at_gait / total;
    }
    const double m = mean(x);
    double variance = 0.0;
    for (double v : x) variance += (v - m) * (v - m);
    variance_sum += variance / static_cast<double>(n);
  }
  g.spectral_entropy_bits = entropy_sum / kMotorCount;
  g.fundamental_energy = fundamental_sum / kMotorCount;
  g.joint_variance = variance_sum / kMotorCount;

  // Cycle periods from the FL hip's upward crossings of its mean.
  const double m = mean(fl);
  std::vector<double> periods;
  double last_crossing = -1.0;
  for (std::size_t t = 1; t < n; ++t) {
    if (fl[t - 1] < m && fl[t] >= m) {
      const double at = static_cast<double>(t - 1) + (m - fl[t - 1]) / (fl[t] - fl[t - 1]);
      if (last_crossing >= 0.0) periods.push_back((at - last_crossing) * dt_s);
      last_crossing = at;
    }
  }
  g.cycles = static_cast<int>(periods.size());
  if (periods.size() >= 2) {
    const double pm = mean(periods);
    double pv = 0.0;
    for (double p : periods) pv += (p - pm) * (p - pm);
    g.periodicity_deviation = std::sqrt(pv / static_cast<double>(periods.size())) / pm;
  }

  double asymmetry = 0.0;
  for (const auto& q : joints) {
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      asymmetry += std::abs(q[joint_index(kFrontLeft, kind)] - q[joint_index(kRearRight, kind)]) +
                   std::abs(q[joint_index(kFrontRight, kind)] - q[joint_index(kRearLeft, kind)]);
    }
  }
  g.diagonal_asymmetry = asymmetry / (static_cast<double>(n) * kJointsPerLeg);
  return g;
}

}  // namespace flocke
