// The HC-SR04's lines through libgpiod 1.6 (Debian 12, Raspberry Pi OS Bookworm): the echo
// edges come as kernel-timestamped events, so the pulse width does not depend on when this
// thread was scheduled.
#include <gpiod.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "client/hardware/hcsr04.h"
#include "proto/error.h"

namespace flocke::hardware {
namespace {

class GpiodSonarPins : public SonarPins {
 public:
  GpiodSonarPins(gpiod_chip* chip, gpiod_line* trigger, gpiod_line* echo)
      : chip_(chip), trigger_(trigger), echo_(echo) {}
  ~GpiodSonarPins() override {
    gpiod_line_release(trigger_);
    gpiod_line_release(echo_);
    gpiod_chip_close(chip_);
  }

  void set_trigger(bool high) override {
    if (high) drain_events();  // edges of an earlier reading are not this one's
    gpiod_line_set_value(trigger_, high ? 1 : 0);
  }

  std::optional<std::chrono::nanoseconds> wait_echo(bool level,
                                                    std::chrono::microseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return std::nullopt;
      const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
      timespec wait{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
      if (gpiod_line_event_wait(echo_, &wait) != 1) return std::nullopt;
      gpiod_line_event event{};
      if (gpiod_line_event_read(echo_, &event) != 0) return std::nullopt;
      const bool rising = event.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
      if (rising == level) {
        return std::chrono::seconds(event.ts.tv_sec) + std::chrono::nanoseconds(event.ts.tv_nsec);
      }
    }
  }

  void sleep(std::chrono::microseconds duration) override { std::this_thread::sleep_for(duration); }

 private:
  void drain_events() {
    timespec none{0, 0};
    gpiod_line_event event{};
    while (gpiod_line_event_wait(echo_, &none) == 1) {
      if (gpiod_line_event_read(echo_, &event) != 0) break;  // never spin on a failing read
    }
  }

  gpiod_chip* chip_;
  gpiod_line* trigger_;
  gpiod_line* echo_;
};

}  // namespace

std::unique_ptr<SonarPins> open_gpiod_sonar_pins(const std::string& chip_name, int trigger_line,
                                                 int echo_line) {
  gpiod_chip* chip = gpiod_chip_open_lookup(chip_name.c_str());
  if (!chip) {
    throw Error(ErrorKind::kUnavailable, "cannot open GPIO chip " + chip_name + ": " +
                                             std::strerror(errno) +
                                             " (is the user in the gpio group?)");
  }
  gpiod_line* trigger = gpiod_chip_get_line(chip, static_cast<unsigned>(trigger_line));
  gpiod_line* echo = gpiod_chip_get_line(chip, static_cast<unsigned>(echo_line));
  if (!trigger || !echo || gpiod_line_request_output(trigger, "flocke-sonar", 0) != 0 ||
      gpiod_line_request_both_edges_events(echo, "flocke-sonar") != 0) {
    const std::string why = std::strerror(errno);
    if (trigger) gpiod_line_release(trigger);
    if (echo) gpiod_line_release(echo);
    gpiod_chip_close(chip);
    throw Error(ErrorKind::kUnavailable, "cannot take GPIO lines " + std::to_string(trigger_line) +
                                             " (trigger) and " + std::to_string(echo_line) +
                                             " (echo) on " + chip_name + ": " + why);
  }
  return std::make_unique<GpiodSonarPins>(chip, trigger, echo);
}

}  // namespace flocke::hardware
