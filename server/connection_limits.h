// How many client connections the server holds, in all and per address, and what the
// connections of one address share: a connection over either cap is refused at accept
// (UNAVAILABLE, naming the setting), so a few hosts cannot take every descriptor, and an
// address's unsent replies are counted together, so many connections of one host cannot
// make the server hold many replies nobody reads. Thread-safe.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace flocke::server {

class ConnectionLimits {
 public:
  // Shared by the connections of one address while any is open.
  struct Address {
    std::string ip;
    std::atomic<std::int64_t> queued_reply_bytes{0};  // replies queued, not yet all written
    std::size_t connections = 0;                      // under the limits' mutex
  };

  ConnectionLimits(std::size_t max_connections, std::size_t max_per_address)
      : max_total_(max_connections), max_per_address_(max_per_address) {}

  // A place for a connection from `ip`, or nullptr and why there is none in `refusal`.
  std::shared_ptr<Address> admit(const std::string& ip, std::string& refusal);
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
