// malloc_trim, coalesced on a timer.
#include "server/memory_trim.h"

#include <malloc.h>

#include <chrono>

namespace flocke::server {

void MemoryTrim::soon() {
  if (pending_.exchange(true)) return;
  boost::asio::post(timer_.get_executor(), [this] {
    timer_.expires_after(std::chrono::seconds(1));  // at most one trim a second
    timer_.async_wait([this](const boost::system::error_code& ec) {
      pending_ = false;
      if (ec) return;
#ifdef __GLIBC__
      ::malloc_trim(0);
#endif
    });
  });
}

}  // namespace flocke::server
