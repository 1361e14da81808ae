// Who is logged in to the dashboard: a random session id (the HttpOnly cookie) names a
// caller and its CSRF token for 12 hours, or until logout. Held in memory only: a server
// restart logs everyone out, and the store never holds a cookie.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "server/handlers/access.h"

namespace flocke::server {

struct WebSession {
  Caller caller;
  std::string csrf;  // sent back on every change, so another site's form cannot act
  std::chrono::steady_clock::time_point expires;
};

class WebSessions {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::hours kLifetime{12};
  static constexpr std::size_t kMaxSessions = 10'000;  // past it, the oldest goes

  // A new session's id (64 hex digits from OpenSSL's RAND_bytes) and its record.
  std::pair<std::string, WebSession> open(const Caller& caller, Clock::time_point now);
  std::optional<WebSession> find(const std::string& id, Clock::time_point now);
  void close(const std::string& id);
  // Every session of a principal (removed, or its token rotated).
  void close_all_of(const std::string& name);
  std::size_t size();

 private:
  std::mutex mutex_;
  std::map<std::string, WebSession> sessions_;
};

// 32 random bytes as hex.
std::string random_hex_token();

// Constant-time comparison, for tokens.
bool same_secret(const std::string& a, const std::string& b);

}  // namespace flocke::server
