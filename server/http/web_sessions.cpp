// Dashboard sessions.
#include "server/http/web_sessions.h"

#include <openssl/crypto.h>
#include <openssl/rand.h>

#include <algorithm>

#include "proto/error.h"

namespace flocke::server {

std::string random_hex_token() {
  unsigned char bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1)
    throw Error(ErrorKind::kIo, "no randomness for a session id (OpenSSL RAND_bytes failed)");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

bool same_secret(const std::string& a, const std::string& b) {
  return a.size() == b.size() && CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

std::pair<std::string, WebSession> WebSessions::open(const Caller& caller, Clock::time_point now) {
  WebSession session{caller, random_hex_token(), now + kLifetime};
  std::string id = random_hex_token();
  std::lock_guard lock(mutex_);
  std::erase_if(sessions_, [now](const auto& s) { return s.second.expires <= now; });
  if (sessions_.size() >= kMaxSessions) {
    const auto oldest = std::min_element(sessions_.begin(), sessions_.end(), [](auto& a, auto& b) {
      return a.second.expires < b.second.expires;
    });
    sessions_.erase(oldest);
  }
  sessions_.emplace(id, session);
  return {id, session};
}

std::optional<WebSession> WebSessions::find(const std::string& id, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return std::nullopt;
  if (it->second.expires <= now) {
    sessions_.erase(it);
    return std::nullopt;
  }
  return it->second;
}

void WebSessions::close(const std::string& id) {
  std::lock_guard lock(mutex_);
  sessions_.erase(id);
}

void WebSessions::close_all_of(const std::string& name) {
  std::lock_guard lock(mutex_);
  std::erase_if(sessions_, [&](const auto& s) { return s.second.caller.name == name; });
}

std::size_t WebSessions::size() {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace flocke::server
