// The HTTP port's threads.
#include "server/http/http_threads.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <latch>

namespace flocke::server {
namespace {

// Lowers the calling thread's CPU priority by `nice_increment` (Linux: a thread's own nice
// value). A failure leaves the priority as it was: it costs speed, never correctness.
void lower_this_thread_priority(int nice_increment) {
  // On Linux setpriority on a thread id sets that thread's nice value alone.
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int now = ::getpriority(PRIO_PROCESS, tid);
  if (now == -1 && errno != 0) return;
  (void)::setpriority(PRIO_PROCESS, tid, now + nice_increment);
}

}  // namespace

HttpThreads::HttpThreads(int store_threads)
    : work_(boost::asio::make_work_guard(io_)), store_(static_cast<std::size_t>(store_threads)) {
  // One task per pool thread, each held until all have started, so every thread runs one.
  auto started = std::make_shared<std::latch>(store_threads);
  for (int i = 0; i < store_threads; ++i) {
    boost::asio::post(store_, [started] {
      lower_this_thread_priority(kNiceIncrement);
      started->arrive_and_wait();
    });
  }
}

HttpThreads::~HttpThreads() { stop(); }

void HttpThreads::start() {
  if (network_.joinable()) return;
  network_ = std::thread([this] {
    lower_this_thread_priority(kNiceIncrement);
    io_.run();
  });
}

void HttpThreads::stop() {
  work_.reset();
  io_.stop();
  if (network_.joinable()) network_.join();
  store_.join();
}

}  // namespace flocke::server
