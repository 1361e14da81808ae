// Signal handlers: only an atomic store and a write(2), both async-signal-safe.
#include "client/robot/stop_signals.h"

#include <signal.h>
#include <unistd.h>

namespace flocke::robot {
namespace {

StopFlag* g_stop = nullptr;
std::atomic<bool> g_signal_received{false};

void on_signal(int signal) {
  g_signal_received.store(true);
  if (g_stop == nullptr) return;
  const int level = g_stop->load() == 0 ? 1 : (signal == SIGINT ? 2 : 1);
  if (level > g_stop->load()) g_stop->store(level);
  static const char kFirst[] =
      "\nflocke-robot: stopping: standing, pushing the brain (Ctrl-C again: stop at once)\n";
  static const char kSecond[] = "\nflocke-robot: stopping at once; the brain is spooled\n";
  const char* text = level == 1 ? kFirst : kSecond;
  const std::size_t size = level == 1 ? sizeof(kFirst) - 1 : sizeof(kSecond) - 1;
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, text, size);
}

}  // namespace

bool stop_signal_received() { return g_signal_received.load(); }

void install_stop_signals(StopFlag& stop) {
  static_assert(StopFlag::is_always_lock_free, "a signal handler may only touch lock-free atomics");
  g_stop = &stop;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

}  // namespace flocke::robot
