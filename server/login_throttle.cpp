// Per-address delays and log advice for wrong tokens.
#include "server/login_throttle.h"

#include <algorithm>

namespace flocke::server {

LoginThrottle::LoginThrottle() : LoginThrottle(Policy{}) {}

LoginThrottle::Clock::duration LoginThrottle::delay_after(int failures) const {
  if (failures < policy_.free_failures) return Clock::duration::zero();
  const int doublings = std::min(failures - policy_.free_failures, 30);
  const auto delay = policy_.first_delay * (std::int64_t{1} << doublings);
  return std::min<Clock::duration>(delay, policy_.max_delay);
}

std::optional<LoginThrottle::Clock::duration> LoginThrottle::admit(const std::string& address,
                                                                   Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto it = records_.find(address);
  if (it == records_.end()) return Clock::duration::zero();
  Record& r = it->second;
  if (now - r.last_failure > policy_.forget_after) {
    records_.erase(it);
    return Clock::duration::zero();
  }
  if (r.failures < policy_.free_failures) return Clock::duration::zero();
  const Clock::time_point slot = std::max(now, r.next_check);
  if (slot - now > policy_.max_delay) return std::nullopt;
  r.next_check = slot + delay_after(r.failures);
  return slot - now;
}

LoginThrottle::LogAdvice LoginThrottle::failed(const std::string& address, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  if (!records_.count(address)) make_room(now);
  Record& r = records_[address];
  if (r.failures > 0 && now - r.last_failure > policy_.forget_after) r = Record{};
  if (r.failures == 0) r.log_window_start = now;
  ++r.failures;
  r.last_failure = now;
  r.next_check = std::max(r.next_check, now + delay_after(r.failures));

  LogAdvice advice;
  if (now - r.log_window_start >= std::chrono::minutes(1)) {
    advice.left_out = r.left_out;
    r.left_out = 0;
    r.logged_in_window = 0;
    r.log_window_start = now;
  }
  if (r.logged_in_window < policy_.logged_per_minute) {
    ++r.logged_in_window;
    advice.log_this = true;
  } else {
    ++r.left_out;
  }
  return advice;
}

void LoginThrottle::succeeded(const std::string& address) {
  std::lock_guard lock(mutex_);
  records_.erase(address);
}

void LoginThrottle::make_room(Clock::time_point now) {
  if (records_.size() < policy_.max_addresses) return;
  // The forgotten go first, in one sweep a minute at most (a sweep reads every record).
  if (now - last_sweep_ >= std::chrono::minutes(1)) {
    last_sweep_ = now;
    std::erase_if(records_, [&](const auto& entry) {
      return now - entry.second.last_failure > policy_.forget_after;
    });
  }
  // Still full (guesses from very many addresses): any one goes, in constant time.
  if (records_.size() >= policy_.max_addresses) records_.erase(records_.begin());
}

}  // namespace flocke::server
