// Freed memory back to the system. glibc keeps what a large reply, a large frame or a
// burst of connections freed in its arenas, so after a hostile burst the server's RSS
// would stay at its peak; malloc_trim hands the free pages back. Requests coalesce: one
// trim runs on the io threads a second after the first request, so at most one a second.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>

#include <atomic>

namespace flocke::server {

class MemoryTrim {
 public:
  explicit MemoryTrim(boost::asio::io_context& io) : timer_(boost::asio::make_strand(io)) {}
  // Thread-safe; returns at once.
  void soon();

 private:
  boost::asio::steady_timer timer_;  // on a strand of its own
  std::atomic<bool> pending_{false};
};

}  // namespace flocke::server
