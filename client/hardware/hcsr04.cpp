// HC-SR04 timing and its median filter.
#include "client/hardware/hcsr04.h"

#include <algorithm>

namespace flocke::hardware {

HcSr04::HcSr04(SonarPins& pins, const HcSr04Config& config) : pins_(pins), config_(config) {
  window_.fill(config_.max_cm);
}

float HcSr04::measure_once_cm() {
  pins_.set_trigger(false);
  pins_.sleep(std::chrono::microseconds(2));
  pins_.set_trigger(true);
  pins_.sleep(config_.trigger);
  pins_.set_trigger(false);
  const auto rise = pins_.wait_echo(true, config_.timeout);
  if (!rise) {
    ++timeouts_;
    return config_.max_cm;
  }
  const auto fall = pins_.wait_echo(false, config_.timeout);
  if (!fall) {
    ++timeouts_;
    return config_.max_cm;
  }
  const double seconds = std::chrono::duration<double>(*fall - *rise).count();
  const float cm = static_cast<float>(seconds * config_.speed_of_sound_cm_s / 2.0);
  return cm > config_.max_cm ? config_.max_cm : std::max(cm, config_.min_cm);
}

float HcSr04::measure_cm() {
  window_[next_] = measure_once_cm();
  next_ = (next_ + 1) % kSonarMedianOf;
  return median_cm();
}

float HcSr04::median_cm() const {
  std::array<float, kSonarMedianOf> sorted = window_;
  std::nth_element(sorted.begin(), sorted.begin() + kSonarMedianOf / 2, sorted.end());
  return sorted[kSonarMedianOf / 2];
}

SonarThread::SonarThread(std::unique_ptr<SonarPins> pins, const HcSr04Config& config,
                         std::chrono::milliseconds gap)
    : pins_(std::move(pins)), sensor_(*pins_, config), gap_(gap), latest_cm_(config.max_cm) {
  thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_relaxed)) {
      latest_cm_.store(sensor_.measure_cm(), std::memory_order_relaxed);
      timeouts_.store(sensor_.timeouts(), std::memory_order_relaxed);
      pins_->sleep(std::chrono::duration_cast<std::chrono::microseconds>(gap_));
    }
  });
}

SonarThread::~SonarThread() {
  stop_.store(true);
  thread_.join();
}

}  // namespace flocke::hardware
