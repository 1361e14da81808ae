// How many client connections the server holds, in all and per address, and what the
// connections of one address share: a connection over either cap is refused at accept
// (UNAVAILABLE, naming the setting), so a few hosts cannot take every descriptor; an
// address's queued replies and events are counted together, so many connections of one
// host cannot make the server hold many answers nobody reads. An address is an IPv4
// address, or an IPv6 /64 (what one host or one site is given). Thread-safe.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio/ip/address.hpp>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace flocke::server {

// "192.0.2.7", or "2001:db8:1:2::/64" for any address of that /64.
std::string address_key(const boost::asio::ip::address& address);

class ConnectionLimits {
 public:
  // Shared by the connections of one address while any is open.
  class Address {
   public:
    explicit Address(std::string key) : key_(std::move(key)) {}
    const std::string& key() const { return key_; }

    // Replies queued for its connections, not yet all written.
    std::int64_t queued_reply_bytes() const { return queued_reply_bytes_.load(); }
    // Adds `delta`; when that brings the replies to `budget` or under, wakes the waiters.
    void add_reply_bytes(std::int64_t delta, std::int64_t budget);
    // With replies over `budget`: keeps `wake` to call once they are under it, and returns
    // true; otherwise returns false at once (and `wake` is never called).
    bool wait_for_room(std::int64_t budget, std::function<void()> wake);

    // Events (shared by watchers, counted once per connection holding them).
    std::atomic<std::int64_t> queued_event_bytes{0};

   private:
    friend class ConnectionLimits;
    std::string key_;
    std::atomic<std::int64_t> queued_reply_bytes_{0};
    std::atomic<bool> has_waiters_{false};
    std::mutex waiters_mutex_;
    std::vector<std::function<void()>> waiters_;
    std::size_t connections_ = 0;  // under the limits' mutex
  };

  ConnectionLimits(std::size_t max_connections, std::size_t max_per_address)
      : max_total_(max_connections), max_per_address_(max_per_address) {}

  // A place for a connection from address `key`, or nullptr and why there is none in
  // `refusal`.
  std::shared_ptr<Address> admit(const std::string& key, std::string& refusal);
  // Gives back the place admit() gave.
  void release(const std::shared_ptr<Address>& place);

  std::size_t total() const;

 private:
  std::size_t max_total_;
  std::size_t max_per_address_;
  mutable std::mutex mutex_;
  std::size_t total_ = 0;
  std::unordered_map<std::string, std::shared_ptr<Address>> addresses_;
};

}  // namespace flocke::server
