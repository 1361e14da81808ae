// Counting connections against the caps, and what an address's connections share.
#include "server/connection_limits.h"

#include <fmt/core.h>

namespace flocke::server {

std::string address_key(const boost::asio::ip::address& address) {
  if (address.is_v4()) return address.to_string();
  const auto v6 = address.to_v6();
  if (v6.is_v4_mapped()) return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6).to_string();
  const auto bytes = v6.to_bytes();
  return fmt::format("{:x}:{:x}:{:x}:{:x}::/64", bytes[0] << 8 | bytes[1], bytes[2] << 8 | bytes[3],
                     bytes[4] << 8 | bytes[5], bytes[6] << 8 | bytes[7]);
}

void ConnectionLimits::Address::add_reply_bytes(std::int64_t delta, std::int64_t budget) {
  const std::int64_t now = queued_reply_bytes_.fetch_add(delta) + delta;
  // Sequentially consistent with wait_for_room's store-then-load: one of the two sees the
  // other, so no waiter sleeps through the moment the replies go under the budget.
  if (delta >= 0 || now > budget || !has_waiters_.load()) return;
  std::vector<std::function<void()>> woken;
  {
    std::lock_guard lock(waiters_mutex_);
    woken.swap(waiters_);
    has_waiters_ = false;
  }
  for (auto& wake : woken) wake();
}

bool ConnectionLimits::Address::wait_for_room(std::int64_t budget, std::function<void()> wake) {
  std::lock_guard lock(waiters_mutex_);
  has_waiters_ = true;
  if (queued_reply_bytes_.load() <= budget) {
    has_waiters_ = !waiters_.empty();
    return false;
  }
  waiters_.push_back(std::move(wake));
  return true;
}

std::shared_ptr<ConnectionLimits::Address> ConnectionLimits::admit(const std::string& key,
                                                                   std::string& refusal) {
  std::lock_guard lock(mutex_);
  if (total_ >= max_total_) {
    refusal = "the server holds " + std::to_string(total_) +
              " connections, the most it takes (max_connections); try again later";
    return nullptr;
  }
  std::shared_ptr<Address>& place = addresses_[key];
  if (!place) place = std::make_shared<Address>(key);
  if (place->connections_ >= max_per_address_) {
    refusal = "the server holds " + std::to_string(place->connections_) + " connections from " +
              key +
              ", the most it takes from one address (max_connections_per_address); close some "
              "or raise the setting";
    return nullptr;
  }
  ++place->connections_;
  ++total_;
  return place;
}

void ConnectionLimits::release(const std::shared_ptr<Address>& place) {
  std::lock_guard lock(mutex_);
  --total_;
  if (--place->connections_ == 0) addresses_.erase(place->key());
}

std::size_t ConnectionLimits::total() const {
  std::lock_guard lock(mutex_);
  return total_;
}

}  // namespace flocke::server
