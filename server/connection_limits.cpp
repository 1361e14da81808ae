// Counting connections against the caps.
#include "server/connection_limits.h"

namespace flocke::server {

std::shared_ptr<ConnectionLimits::Address> ConnectionLimits::admit(const std::string& ip,
                                                                   std::string& refusal) {
  std::lock_guard lock(mutex_);
  if (total_ >= max_total_) {
    refusal = "the server holds " + std::to_string(total_) +
              " connections, the most it takes (max_connections); try again later";
    return nullptr;
  }
  std::shared_ptr<Address>& place = addresses_[ip];
  if (!place) {
    place = std::make_shared<Address>();
    place->ip = ip;
  }
  if (place->connections >= max_per_address_) {
    refusal = "the server holds " + std::to_string(place->connections) + " connections from " +
              ip +
              ", the most it takes from one address (max_connections_per_address); close some "
              "or raise the setting";
    return nullptr;
  }
  ++place->connections;
  ++total_;
  return place;
}

void ConnectionLimits::release(const std::shared_ptr<Address>& place) {
  std::lock_guard lock(mutex_);
  --total_;
  if (--place->connections == 0) addresses_.erase(place->ip);
}

std::size_t ConnectionLimits::total() const {
  std::lock_guard lock(mutex_);
  return total_;
}

}  // namespace flocke::server
