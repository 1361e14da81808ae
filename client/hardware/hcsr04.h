// The HC-SR04 ultrasonic ranger: a 10 us trigger pulse, then the echo line is high for the
// sound's round trip (d = t * 343 m/s / 2). A reading whose echo never rises or never falls
// within 30 ms, or lies beyond 400 cm, is "nothing in range" (400 cm, as the kit); one under
// 2 cm is 2 cm (the kit's 400 would call a nose against the wall open space). The
// distance is the median of the last 5 readings. One reading takes up to 60 ms, longer than
// a 50 Hz step, so on the robot a thread of its own measures (SonarThread) and the loop
// reads the latest median without waiting.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace flocke::hardware {

// The two GPIO lines as the ranger needs them. On the Pi: libgpiod (open_gpiod_sonar_pins);
// in the tests, a model of the sensor on a virtual clock.
class SonarPins {
 public:
  virtual ~SonarPins() = default;
  virtual void set_trigger(bool high) = 0;
  // Waits until the echo line is at `level`; the time it got there, or nullopt when the
  // timeout passed first.
  virtual std::optional<std::chrono::nanoseconds> wait_echo(bool level,
                                                            std::chrono::microseconds timeout) = 0;
  virtual void sleep(std::chrono::microseconds duration) = 0;
};

struct HcSr04Config {
  std::chrono::microseconds trigger{10};
  std::chrono::microseconds timeout{30000};
  float min_cm = 2.0f;
  float max_cm = 400.0f;  // also the "nothing in range" reading
  float speed_of_sound_cm_s = 34300.0f;
};

inline constexpr int kSonarMedianOf = 5;

class HcSr04 {
 public:
  explicit HcSr04(SonarPins& pins, const HcSr04Config& config = {});

  // One trigger and echo: centimetres, max_cm when nothing valid came back.
  float measure_once_cm();
  // measure_once_cm() into the window of the last 5; returns their median.
  float measure_cm();
  float median_cm() const;
  long timeouts() const { return timeouts_; }

 private:
  SonarPins& pins_;
  HcSr04Config config_;
  std::array<float, kSonarMedianOf> window_;
  int next_ = 0;
  long timeouts_ = 0;
};

// Measures continuously on its own thread (a reading, then `gap`), publishing the median.
class SonarThread {
 public:
  // `gap` after each echo: the datasheet's 60 ms cycle, so no echo of the last ping is
  // taken for this one's.
  SonarThread(std::unique_ptr<SonarPins> pins, const HcSr04Config& config = {},
              std::chrono::milliseconds gap = std::chrono::milliseconds(60));
  ~SonarThread();
  float latest_cm() const { return latest_cm_.load(std::memory_order_relaxed); }
  long timeouts() const { return timeouts_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<SonarPins> pins_;
  HcSr04 sensor_;
  std::chrono::milliseconds gap_;
  std::atomic<float> latest_cm_;
  std::atomic<long> timeouts_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The Pi's GPIO through libgpiod: `trigger_line` as an output, `echo_line` as both-edge
// events on `chip` (gpiochip0 on a Pi 4). Throws Error(kUnavailable) naming the chip and
// line when they cannot be had.
std::unique_ptr<SonarPins> open_gpiod_sonar_pins(const std::string& chip, int trigger_line,
                                                 int echo_line);

}  // namespace flocke::hardware
