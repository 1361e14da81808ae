// Wrong tokens, per address: after a few, each further Hello from that address waits a
// delay that doubles with every failure (up to a cap) before its token is checked, and
// Hellos sent at once wait in turn, so guessing costs time rather than the server's CPU.
// A Hello whose turn would come later than one delay cap ahead is turned away at once
// (the queue behind an address never grows past one cap). Only the first failures of a
// minute are logged one by one; the rest are summed in one line. A good token, or a quiet
// spell, forgets an address. Thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

namespace flocke::server {

class LoginThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  struct Policy {
    int free_failures = 3;                           // checked at once until this many
    std::chrono::milliseconds first_delay{100};      // then this, doubling per failure
    // Under the clients' 5 s connect timeout, so a good token behind a bad one still gets in.
    std::chrono::milliseconds max_delay{4'000};
    std::chrono::seconds forget_after{600};          // no failure this long: forgotten
    int logged_per_minute = 3;                       // failures logged one by one
    std::size_t max_addresses = 65'536;              // addresses remembered at once
  };
  // What to log of a failure: itself, and how many were left out before it.
  struct LogAdvice {
    bool log_this = false;
    std::uint64_t left_out = 0;  // failures of the last minute that were not logged
  };

  LoginThrottle();
  explicit LoginThrottle(Policy policy) : policy_(policy) {}

  // How long a Hello from `address` arriving at `now` waits before its token is checked
  // (reserved, so the next Hello from there waits after it), or nullopt: turned away, its
  // turn would be more than max_delay ahead.
  std::optional<Clock::duration> admit(const std::string& address, Clock::time_point now);
  LogAdvice failed(const std::string& address, Clock::time_point now);
  void succeeded(const std::string& address);

  // The delay after `failures` wrong tokens (0 below free_failures).
  Clock::duration delay_after(int failures) const;

 private:
  struct Record {
    int failures = 0;
    Clock::time_point last_failure;
    Clock::time_point next_check;  // no token from here is checked before this
    Clock::time_point log_window_start;
    int logged_in_window = 0;
    std::uint64_t left_out = 0;
  };
  void make_room(Clock::time_point now);

  Policy policy_;
  std::mutex mutex_;
  std::unordered_map<std::string, Record> records_;
  Clock::time_point last_sweep_{};
};

}  // namespace flocke::server
