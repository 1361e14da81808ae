// The server's small parts on their own, without a process: the log's escaping of client
// text, the wrong-token throttle (on a hand-moved clock), the connection caps, the write
// queue's pieces and accounting, and the HTTP port's lowered threads.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <future>
#include <latch>
#include <string>
#include <vector>

#include "server/connection_limits.h"
#include "server/http/http_threads.h"
#include "server/log_text.h"
#include "server/login_throttle.h"
#include "server/write_queue.h"

namespace flocke::server {
namespace {

using namespace std::chrono_literals;

TEST(LogText, NewlinesControlsAndOddBytesAreEscapedAndPrintableTextPasses) {
  EXPECT_EQ(log_text("flocke-robot 0.1.0"), "flocke-robot 0.1.0");
  EXPECT_EQ(log_text("a\nb\r\tc\\d"), "a\\nb\\r\\tc\\\\d");
  EXPECT_EQ(log_text(std::string("\x1b[2J\x00\x7f", 6)), "\\x1b[2J\\x00\\x7f");
  EXPECT_EQ(log_text("Zürich ✓"), "Zürich ✓");               // well-formed UTF-8 stays
  EXPECT_EQ(log_text("\xc3\x28 \xe2\x82"), "\\xc3( \\xe2\\x82");  // broken sequences do not
  EXPECT_EQ(log_text("\xc0\xaf"), "\\xc0\\xaf");               // an overlong '/'
  EXPECT_EQ(log_text("\xc2\x9b"), "\\xc2\\x9b");               // C1 CSI, which terminals obey
  EXPECT_EQ(log_text("\xed\xa0\x80"), "\\xed\\xa0\\x80");      // a surrogate
}

TEST(LogText, LongTextIsCutAndSaysHowLongItWas) {
  const std::string long_text(1'000'000, 'x');
  const std::string logged = log_text(long_text);
  EXPECT_EQ(logged, std::string(kLogTextBytes, 'x') + "... (1000000 bytes)");
  // A character the cut goes through is escaped, not half printed.
  const std::string cut = log_text(std::string(kLogTextBytes - 1, 'x') + "ü" + "tail");
  EXPECT_EQ(cut.rfind(std::string(kLogTextBytes - 1, 'x') + "\\xc3", 0), 0u) << cut;
}

TEST(LoginThrottle, AfterTheFreeFailuresEachHelloWaitsLongerAndHellosAtOnceWaitInTurn) {
  LoginThrottle throttle;  // 3 free, then 100 ms doubling, up to 4 s
  auto t = LoginThrottle::Clock::time_point() + 1h;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(throttle.admit("10.0.0.1", t), 0s) << i;
    throttle.failed("10.0.0.1", t);
  }
  EXPECT_EQ(throttle.admit("10.0.0.1", t), 100ms);
  throttle.failed("10.0.0.1", t + 100ms);  // failure 4
  t += 100ms;
  EXPECT_EQ(throttle.admit("10.0.0.1", t), 200ms);
  // A second Hello sent at the same moment waits behind the first.
  EXPECT_EQ(throttle.admit("10.0.0.1", t), 200ms + 200ms);
  EXPECT_EQ(throttle.admit("10.0.0.2", t), 0s) << "another address waits for nobody";
  EXPECT_EQ(throttle.delay_after(40), 4s) << "the delay has a cap";
  // A good token forgets the address.
  throttle.succeeded("10.0.0.1");
  EXPECT_EQ(throttle.admit("10.0.0.1", t), 0s);
}

TEST(LoginThrottle, HellosQueuedMoreThanOneCapAheadAreTurnedAway) {
  LoginThrottle throttle;
  auto t = LoginThrottle::Clock::time_point() + 1h;
  for (int i = 0; i < 10; ++i) throttle.failed("10.0.0.1", t);  // the delay is at its cap
  int admitted = 0, turned_away = 0;
  for (int i = 0; i < 20; ++i) {
    const auto wait = throttle.admit("10.0.0.1", t);
    if (!wait) {
      ++turned_away;
      continue;
    }
    ++admitted;
    EXPECT_LE(*wait, throttle.delay_after(10)) << "a Hello waits at most one cap";
  }
  EXPECT_EQ(admitted, 1);
  EXPECT_EQ(turned_away, 19);
  // Once the queue has moved on, the address is admitted again.
  EXPECT_TRUE(throttle.admit("10.0.0.1", t + 5s).has_value());
}

TEST(LoginThrottle, AQuietSpellForgetsAnAddress) {
  LoginThrottle throttle;
  auto t = LoginThrottle::Clock::time_point() + 1h;
  for (int i = 0; i < 6; ++i) throttle.failed("10.0.0.1", t);
  EXPECT_GT(throttle.admit("10.0.0.1", t), 0s);
  EXPECT_EQ(throttle.admit("10.0.0.1", t + 11min), 0s);
}

TEST(LoginThrottle, TheFirstFailuresOfAMinuteAreLoggedAndTheRestCounted) {
  LoginThrottle throttle;
  auto t = LoginThrottle::Clock::time_point() + 1h;
  int logged = 0;
  for (int i = 0; i < 50; ++i) logged += throttle.failed("10.0.0.1", t + i * 100ms).log_this;
  EXPECT_EQ(logged, 3);
  const auto next_minute = throttle.failed("10.0.0.1", t + 61s);
  EXPECT_TRUE(next_minute.log_this);
  EXPECT_EQ(next_minute.left_out, 47u);
}

TEST(LoginThrottle, AddressesAreRememberedOnlyUpToTheCap) {
  LoginThrottle::Policy policy;
  policy.max_addresses = 100;
  LoginThrottle throttle(policy);
  auto t = LoginThrottle::Clock::time_point() + 1h;
  for (int i = 0; i < 10'000; ++i) {
    for (int k = 0; k < 4; ++k) throttle.failed("10.0." + std::to_string(i) + ".1", t + i * 1ms);
  }
  t += 10s;
  // The newest is remembered (and delayed); at most 100 are.
  EXPECT_GT(throttle.admit("10.0.9999.1", t), 0s);
  int remembered = 0;
  for (int i = 0; i < 10'000; ++i)
    remembered += throttle.admit("10.0." + std::to_string(i) + ".1", t) != 0s;
  EXPECT_LE(remembered, 100);
}

TEST(ConnectionLimits, AnAddressIsAnIpv4AddressOrAnIpv6Slash64) {
  using boost::asio::ip::make_address;
  EXPECT_EQ(address_key(make_address("192.0.2.7")), "192.0.2.7");
  EXPECT_EQ(address_key(make_address("::ffff:192.0.2.7")), "192.0.2.7");
  EXPECT_EQ(address_key(make_address("2001:db8:1:2:aaaa::1")), "2001:db8:1:2::/64");
  EXPECT_EQ(address_key(make_address("2001:db8:1:2:ffff:ffff:ffff:ffff")), "2001:db8:1:2::/64");
  EXPECT_EQ(address_key(make_address("::1")), "0:0:0:0::/64");
}

TEST(ConnectionLimits, AWaiterIsWokenOnceTheAddressRepliesGoUnderTheBudget) {
  ConnectionLimits limits(10, 10);
  std::string why;
  auto place = limits.admit("10.0.0.1", why);
  EXPECT_FALSE(place->wait_for_room(100, [] {})) << "under the budget: no wait";
  place->add_reply_bytes(150, 100);
  int woken = 0;
  EXPECT_TRUE(place->wait_for_room(100, [&] { ++woken; }));
  place->add_reply_bytes(-40, 100);  // 110: still over
  EXPECT_EQ(woken, 0);
  place->add_reply_bytes(-10, 100);  // 100: under
  EXPECT_EQ(woken, 1);
  place->add_reply_bytes(-100, 100);
  EXPECT_EQ(woken, 1) << "a waiter is woken once";
}

TEST(ConnectionLimits, PlacesAreCappedInAllAndPerAddressAndComeBack) {
  ConnectionLimits limits(3, 2);
  std::string why;
  auto a1 = limits.admit("10.0.0.1", why);
  auto a2 = limits.admit("10.0.0.1", why);
  ASSERT_TRUE(a1 && a2);
  EXPECT_EQ(a1, a2) << "connections of one address share one place record";
  EXPECT_FALSE(limits.admit("10.0.0.1", why));
  EXPECT_NE(why.find("max_connections_per_address"), std::string::npos) << why;
  auto b1 = limits.admit("10.0.0.2", why);
  ASSERT_TRUE(b1);
  EXPECT_FALSE(limits.admit("10.0.0.3", why));
  EXPECT_NE(why.find("(max_connections)"), std::string::npos) << why;
  limits.release(a1);
  EXPECT_TRUE(limits.admit("10.0.0.3", why));
  EXPECT_EQ(limits.total(), 3u);
}

std::string written_by(WriteQueue& q, std::size_t chunk) {
  std::string out;
  while (!q.empty()) {
    std::size_t left = chunk;
    for (const auto& b : q.begin_write()) {
      const std::size_t n = std::min(left, b.size());
      out.append(static_cast<const char*>(b.data()), n);
      left -= n;
      if (left == 0) break;
    }
    q.end_write(chunk - left);
  }
  return out;
}

TEST(WriteQueue, PiecesGoOutInOrderWhateverTheWritesTakeAndHeldBytesCountThemWhole) {
  WriteQueue q;
  auto shared = std::make_shared<const std::string>(std::string(100000, 's'));
  q.append(std::string_view("ab"));
  q.append(std::string_view("cd"));  // taken into the piece before
  q.append_shared(shared);
  q.append(std::string(200000, 'L'));  // large: kept as its own piece
  q.append(std::string_view("z"));
  EXPECT_EQ(q.held_bytes(), 4u + 100000 + 200000 + 1);
  EXPECT_EQ(q.held_owned_bytes(), 4u + 200000 + 1);
  // A write that takes part of a piece: that piece is still held whole.
  q.begin_write();
  q.end_write(10);
  EXPECT_EQ(q.held_bytes(), 100000u + 200000 + 1) << "the first piece is out, the shared held";
  const std::string rest = written_by(q, 777);
  EXPECT_EQ(rest, std::string(99994, 's') + std::string(200000, 'L') + "z");
  EXPECT_EQ(q.held_bytes(), 0u);
  EXPECT_EQ(q.held_owned_bytes(), 0u);
}

TEST(WriteQueue, NothingIsAppendedToAPieceAWriteIsReading) {
  WriteQueue q;
  q.append(std::string_view("first"));
  const auto& buffers = q.begin_write();
  ASSERT_EQ(buffers.size(), 1u);
  const void* data = buffers[0].data();
  for (int i = 0; i < 1000; ++i) q.append(std::string_view("more bytes that would move it"));
  EXPECT_EQ(buffers[0].data(), data);
  EXPECT_EQ(std::string(static_cast<const char*>(data), 5), "first");
  q.end_write(5);
  EXPECT_EQ(written_by(q, 4096).size(), 1000u * 29);
}

int this_thread_nice() {
  return ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
}

// The dashboards' work yields the CPU to the robots': every thread of the HTTP port, the
// network one and each store thread, runs 10 nice steps below the server's own.
TEST(HttpThreads, TheNetworkAndEveryStoreThreadRunTenNiceStepsBelowTheServer) {
  const int server_nice = this_thread_nice();
  ASSERT_LE(server_nice, 19 - HttpThreads::kNiceIncrement) << "the tests run too low to see it";
  HttpThreads threads(3);
  threads.start();
  std::promise<int> network;
  boost::asio::post(threads.io(), [&] { network.set_value(this_thread_nice()); });
  EXPECT_EQ(network.get_future().get(), server_nice + HttpThreads::kNiceIncrement);
  // Tasks that wait for each other run on three threads at once: each pool thread is seen.
  std::latch all(3);
  std::vector<std::promise<int>> store(3);
  for (auto& p : store) {
    boost::asio::post(threads.store(), [&all, &p] {
      all.arrive_and_wait();
      p.set_value(this_thread_nice());
    });
  }
  for (auto& p : store) EXPECT_EQ(p.get_future().get(), server_nice + HttpThreads::kNiceIncrement);
  threads.stop();
  EXPECT_EQ(this_thread_nice(), server_nice) << "the caller was lowered too";
}

}  // namespace
}  // namespace flocke::server
