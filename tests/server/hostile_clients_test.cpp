// Clients turned against the server (issue 23), each against a real server process: memory
// a client only announces, replies and events nobody reads, frame times and batch cuts at
// the edges, empty lists, strings that would forge log lines, token guessing, and brain
// states padded with tensors no brain has. Each test names the bound or the reply the
// docs (proto/README.md) promise.
#include <algorithm>
#include <future>
#include <mutex>
#include <random>
#include <thread>

#include "client/lib/session_stream.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "raw_client.h"
#include "server_fixture.h"
#include "server_probes.h"

namespace flocke {
namespace {

using testing::metric;
using testing::PeakResidentBytes;
using testing::RawClient;
using testing::resident_bytes;

constexpr std::int64_t kMiB = 1 << 20;

std::string header_announcing(std::uint32_t length) {
  const auto h = framing::encode_header(length);
  return std::string(h.begin(), h.end());
}

proto::ErrorCode code_of(const std::optional<proto::Envelope>& e) {
  return e && e->has_error() ? e->error().code() : proto::ERROR_UNSPECIFIED;
}

// The next envelope that answers `id` (events and other answers are skipped).
std::optional<proto::Envelope> answer_to(RawClient& c, std::uint64_t id,
                                         std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto e = c.read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!e) return std::nullopt;
    if (e->request_id() == id && !e->has_event()) return e;
  }
  return std::nullopt;
}

proto::Frame frame_at(std::uint64_t sequence, double time_s) {
  proto::Frame f;
  f.set_sequence(sequence);
  f.set_time_s(time_s);
  for (int j = 0; j < 12; ++j) {
    f.add_joint_angle_rad(0.001f * static_cast<float>((sequence * 7 + static_cast<std::uint64_t>(j)) % 997));
    f.add_command(0.002f * static_cast<float>(j));
  }
  f.set_competence(0.5f);
  return f;
}

proto::Request append_request(std::int64_t session, std::uint64_t first, int count,
                              double seconds_per_frame = 0.02) {
  proto::Request r;
  r.mutable_append_frames()->set_session_id(session);
  auto* batch = r.mutable_append_frames()->mutable_batch();
  batch->set_first_sequence(first);
  for (int i = 0; i < count; ++i) {
    const std::uint64_t s = first + static_cast<std::uint64_t>(i);
    *batch->add_frames() = frame_at(s, seconds_per_frame * static_cast<double>(s));
  }
  return r;
}

// `count` framed Ping requests, ids from 2 on.
std::string framed_pings(int count) {
  std::string out;
  for (int i = 0; i < count; ++i) {
    proto::Envelope e;
    e.set_request_id(static_cast<std::uint64_t>(i + 2));
    e.mutable_request()->mutable_ping();
    framing::append_record(e, out);
  }
  return out;
}

class HostileClients : public testing::ServerTest {
 protected:
  std::int64_t start_session(client::ServerConnection& c, const std::string& brain = "rex") {
    proto::Request r;
    r.mutable_start_session()->set_brain(brain);
    return c.call(r).session_started().session().id();
  }
  std::string metrics_page() { return testing::http_get(server_->http_port(), "/metrics"); }
  std::int64_t server_rss() { return resident_bytes(server_->pid()); }
  std::vector<std::string> log_lines() {
    std::vector<std::string> lines;
    std::istringstream in(server_->log());
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
};

// ---- 1. Memory before and after Hello; connection caps ----

TEST_F(HostileClients, BeforeHelloALargeFrameIsRefusedAtItsHeaderAndReservesNothing) {
  const std::int64_t before = server_rss();
  PeakResidentBytes peak(server_->pid());
  std::vector<std::unique_ptr<RawClient>> clients;
  for (int i = 0; i < 8; ++i) {
    clients.push_back(std::make_unique<RawClient>(server_->port()));
    clients.back()->write_bytes(header_announcing(60u << 20));  // under the 64 MiB cap
  }
  for (auto& c : clients) {
    const auto reply = c->read();
    ASSERT_EQ(code_of(reply), proto::TOO_LARGE) << "a frame before Hello was awaited";
    EXPECT_NE(reply->error().message().find("Hello"), std::string::npos)
        << reply->error().message();
    EXPECT_TRUE(c->closed_by_server());
  }
  EXPECT_LT(peak.peak() - before, 16 * kMiB) << "the server reserved what the headers announced";
}

TEST_F(HostileClients, AfterHelloALargeFrameIsHeldOnlyAsFarAsItHasArrived) {
  const std::int64_t before = server_rss();
  std::vector<std::unique_ptr<RawClient>> clients;
  for (int i = 0; i < 4; ++i) {
    clients.push_back(std::make_unique<RawClient>(server_->port()));
    clients.back()->hello(server_->admin_token());
    ASSERT_TRUE(clients.back()->read());
    clients.back()->write_bytes(header_announcing(60u << 20) + std::string(100000, 'x'));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_LT(server_rss() - before, 16 * kMiB)
      << "4 frames announcing 60 MiB, 100 kB of each sent: the server reserved the rest";
  // The frame completes as it arrives, and is then judged (garbage: PROTOCOL).
  clients[0]->write_bytes(std::string((60u << 20) - 100000, 'x'));
  EXPECT_EQ(code_of(clients[0]->read(std::chrono::seconds(20))), proto::PROTOCOL);
}

class HostileClientsCapped : public HostileClients {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "max_connections = 6\nmax_connections_per_address = 4\n";
    return {"--config", config.string()};
  }
  // Hello answered on a new connection from `source`, or the error's code.
  proto::ErrorCode try_hello(std::vector<std::unique_ptr<RawClient>>& held, const char* source,
                             std::string* message = nullptr) {
    held.push_back(std::make_unique<RawClient>(server_->port(), 0, source));
    held.back()->hello(server_->admin_token());
    const auto reply = held.back()->read();
    // No reply at all is neither an admission nor a refusal; the test stops on it.
    if (!reply) ADD_FAILURE() << "no answer to Hello from " << source << "\n" << server_->log();
    if (message && reply && reply->has_error()) *message = reply->error().message();
    if (reply && reply->response().has_hello()) return proto::ERROR_UNSPECIFIED;
    return reply ? code_of(reply) : proto::INTERNAL;
  }
};

TEST_F(HostileClientsCapped, ConnectionsOverTheCapsAreRefusedWithUnavailableAndCounted) {
  std::vector<std::unique_ptr<RawClient>> held;
  // The fixture's admin connection is the first of 127.0.0.1's four.
  for (int i = 0; i < 3; ++i) ASSERT_EQ(try_hello(held, "127.0.0.1"), proto::ERROR_UNSPECIFIED);
  std::string message;
  EXPECT_EQ(try_hello(held, "127.0.0.1", &message), proto::UNAVAILABLE);
  EXPECT_NE(message.find("127.0.0.1"), std::string::npos) << message;
  EXPECT_NE(message.find("max_connections_per_address"), std::string::npos) << message;
  EXPECT_TRUE(held.back()->closed_by_server());
  held.pop_back();
  // Another address still gets in, up to the server's total of 6.
  ASSERT_EQ(try_hello(held, "127.0.0.2"), proto::ERROR_UNSPECIFIED);
  ASSERT_EQ(try_hello(held, "127.0.0.2"), proto::ERROR_UNSPECIFIED);
  EXPECT_EQ(try_hello(held, "127.0.0.3", &message), proto::UNAVAILABLE);
  EXPECT_NE(message.find("max_connections"), std::string::npos) << message;
  held.pop_back();
  // The client library says why, not only that the link closed.
  try {
    connect(server_->admin_token());
    ADD_FAILURE() << "a connection over the cap was let in\n" << server_->log();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUnavailable);
    EXPECT_NE(std::string(e.what()).find("max_connections"), std::string::npos) << e.what();
  }
  // A connection that closes frees its place.
  held.erase(held.begin());
  proto::ErrorCode code = proto::UNAVAILABLE;
  for (int i = 0; i < 100 && code != proto::ERROR_UNSPECIFIED; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    code = try_hello(held, "127.0.0.1");
    if (code != proto::ERROR_UNSPECIFIED) held.pop_back();
  }
  EXPECT_EQ(code, proto::ERROR_UNSPECIFIED);
  const std::string page = metrics_page();
  EXPECT_GE(metric(page, "flocke_connections_refused_total"), 2) << page;
  EXPECT_EQ(metric(page, "flocke_max_connections"), 6) << page;
  EXPECT_EQ(metric(page, "flocke_max_connections_per_address"), 4) << page;
  EXPECT_EQ(metric(page, "flocke_max_hello_frame_bytes"), 4096) << page;
}

// ---- 2. Replies nobody reads ----

TEST_F(HostileClients, AClientThatReadsNoRepliesIsNoLongerReadAndHoldsLittleMemory) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  admin_->call(append_request(session, 0, 10000));
  admin_->call(append_request(session, 10000, 10000));
  RawClient viewer(server_->port(), 4096);
  viewer.hello(server_->admin_token());
  ASSERT_TRUE(viewer.read());
  const std::int64_t before = server_rss();
  PeakResidentBytes peak(server_->pid());
  std::string requests;
  for (int i = 0; i < 150; ++i) {
    proto::Envelope e;
    e.set_request_id(static_cast<std::uint64_t>(100 + i));
    e.mutable_request()->mutable_read_frames()->set_session_id(session);
    e.mutable_request()->mutable_read_frames()->set_limit(20000);
    framing::append_record(e, requests);
  }
  viewer.write_bytes(requests);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the old server answered ~40 a second
  EXPECT_LT(peak.peak() - before, 64 * kMiB)
      << "150 answers of 20,000 frames each were queued for a client that reads none";
  // Reading again, it gets the answers, in order.
  for (int i = 0; i < 10; ++i) {
    const auto reply = viewer.read(std::chrono::seconds(20));
    ASSERT_TRUE(reply) << "answer " << i;
    EXPECT_EQ(reply->request_id(), static_cast<std::uint64_t>(100 + i));
    EXPECT_EQ(reply->response().frames().frames_size(), 20000);
  }
}

TEST_F(HostileClients, PingsWhosePongsAreNeverReadStopBeingRead) {
  RawClient pinger(server_->port(), 4096);
  pinger.hello(server_->admin_token());
  ASSERT_TRUE(pinger.read());
  const std::string pings = framed_pings(2'000'000);
  const std::int64_t before = server_rss();
  PeakResidentBytes peak(server_->pid());
  // Write until the server takes nothing for 2 s (or 20 s have passed): past the kernel's
  // socket buffers (several MB) it stops reading.
  std::size_t written = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (written < pings.size() && std::chrono::steady_clock::now() < deadline) {
    const std::size_t now = pinger.write_for(pings.substr(written), std::chrono::seconds(2));
    if (now == 0) break;
    written += now;
  }
  EXPECT_LT(written, pings.size() / 2) << "the server read on with its pongs unread";
  EXPECT_LT(peak.peak() - before, 16 * kMiB) << written << " bytes of pings were taken";
}

class HostileClientsStall : public HostileClients {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "write_stall_timeout_s = 2\n";
    return {"--config", config.string()};
  }
};

TEST_F(HostileClientsStall, AConnectionWhoseRepliesStayUnreadIsClosedAfterTheTimeout) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  admin_->call(append_request(session, 0, 10000));
  RawClient viewer(server_->port(), 4096);
  viewer.hello(server_->admin_token());
  ASSERT_TRUE(viewer.read());
  std::string requests;
  for (int i = 0; i < 20; ++i) {
    proto::Envelope e;
    e.set_request_id(static_cast<std::uint64_t>(i + 2));
    e.mutable_request()->mutable_read_frames()->set_session_id(session);
    framing::append_record(e, requests);
  }
  viewer.write_bytes(requests);
  double stalled = 0;
  for (int i = 0; i < 100 && stalled < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stalled = metric(metrics_page(), "flocke_connections_closed_unread_total");
  }
  EXPECT_EQ(stalled, 1) << "a client that read nothing for 2 s was not closed";
  // A client that reads slowly but steadily is not closed.
  auto reader = connect(server_->admin_token());
  for (int i = 0; i < 5; ++i) {
    proto::Request r;
    r.mutable_read_frames()->set_session_id(session);
    EXPECT_NO_THROW(reader->call(r));
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
  }
  EXPECT_EQ(metric(metrics_page(), "flocke_connections_closed_unread_total"), 1);
}

TEST_F(HostileClientsStall, AConnectionClosingAfterAnErrorThatTakesNothingIsClosedAtTheDeadline) {
  RawClient pinger(server_->port(), 4096);
  pinger.hello(server_->admin_token());
  ASSERT_TRUE(pinger.read());
  // Pongs that fill its socket buffers, but under 1 MiB.
  const std::string pings = framed_pings(300'000);
  pinger.write_for(pings, std::chrono::seconds(10));
  pinger.write_bytes(std::string("\x00\x00\x00\x02\xff\xff", 6));  // a bad frame: PROTOCOL, close
  double open = 2;
  for (int i = 0; i < 150 && open > 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    open = metric(metrics_page(), "flocke_connections");
  }
  EXPECT_EQ(open, 1) << "a connection closing with answers nobody takes stayed open";
}

TEST_F(HostileClients, AServerStoppedBesideAClientThatTakesNothingStopsCleanly) {
  RawClient pinger(server_->port(), 4096);
  pinger.hello(server_->admin_token());
  ASSERT_TRUE(pinger.read());
  const std::string pings = framed_pings(600'000);
  pinger.write_for(pings, std::chrono::seconds(5));
  admin_.reset();
  EXPECT_EQ(server_->stop(), 0) << server_->log();
}

// ---- 3. Silent watchers ----

TEST_F(HostileClients, TwoHundredSilentWatchersAreSkippedAndHoldLittleMemory) {
  auto stream = start_robot_stream(200);
  std::vector<std::unique_ptr<RawClient>> watchers;
  proto::Request watch;
  watch.mutable_watch_session()->set_session_id(stream->id());
  for (int i = 0; i < 200; ++i) {
    watchers.push_back(std::make_unique<RawClient>(server_->port(), 4096));
    watchers.back()->hello(server_->admin_token());
    ASSERT_TRUE(watchers.back()->read());
    watchers.back()->send_request(2, watch);
    ASSERT_TRUE(answer_to(*watchers.back(), 2)) << "watcher " << i;
  }
  const std::int64_t before = server_rss();
  PeakResidentBytes peak(server_->pid());
  constexpr std::uint64_t kFrames = 60000;  // ~12 MB of frame events for every watcher
  for (std::uint64_t i = 0; i < kFrames; ++i) stream->add(frame_at(i, 0.005 * static_cast<double>(i)));
  Brain brain(BrainConfig{});
  const auto end = stream->finish(save_brain_state(brain), "{}", std::chrono::seconds(120));
  EXPECT_EQ(end.frames_stored, static_cast<std::int64_t>(kFrames));
  EXPECT_LT(peak.peak() - before, 64 * kMiB)
      << "each silent watcher held its own copy of the frames it was behind on";
  EXPECT_GT(metric(metrics_page(), "flocke_events_skipped_total"), 0);
  // A watcher that reads again learns how many frames it missed.
  std::uint64_t got = 0, skipped = 0;
  for (int i = 0; i < 100000; ++i) {
    const auto e = watchers[7]->read(std::chrono::seconds(2));
    if (!e) break;
    if (e->event().has_frames()) got += static_cast<std::uint64_t>(e->event().frames().frames_size());
    skipped += e->event().skipped_frames();
    if (e->event().has_watch_ended()) break;
  }
  EXPECT_GT(skipped, 0u);
  EXPECT_EQ(got + skipped, kFrames) << "frames neither delivered nor reported skipped";
}

class HostileClientsSlowViewer : public HostileClients {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "viewer_queue_bytes = 262144\nreply_queue_bytes = 65536\n";
    return {"--config", config.string()};
  }
};

TEST_F(HostileClientsSlowViewer, AViewerSlowerThanTheRobotStillHasItsRequestsAnswered) {
  auto stream = start_robot_stream(50);
  std::atomic<bool> streaming{true};
  std::thread robot([&] {
    // About 5,000 frames a second, for 10 s: more events than the viewer reads.
    for (std::uint64_t i = 0; i < 50'000 && streaming; ++i) {
      stream->add(frame_at(i, 0.0002 * static_cast<double>(i)));
      if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  RawClient viewer(server_->port(), 4096);
  viewer.hello(server_->admin_token());
  ASSERT_TRUE(viewer.read());
  proto::Request watch;
  watch.mutable_watch_session()->set_session_id(stream->id());
  viewer.send_request(2, watch);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // its queue fills with events
  proto::Request list;
  list.mutable_list_brains();
  const auto sent = std::chrono::steady_clock::now();
  viewer.send_request(3, list);
  // It reads about 200 kB/s (4 kB every 20 ms), slower than the events come.
  bool answered = false;
  while (!answered && std::chrono::steady_clock::now() - sent < std::chrono::seconds(8)) {
    const auto e = viewer.read(std::chrono::milliseconds(20));
    answered = e && e->request_id() == 3 && e->response().has_brains();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  streaming = false;  // the stream was planned for 10 s: the answer came while it ran
  robot.join();
  EXPECT_TRUE(answered) << "a slow viewer's request waited for the robot to stop";
}

// ---- 4. Frame times ----

TEST_F(HostileClients, AFrameTimeOutsideTheDocumentedRangeIsRefusedAndEveryAckedFrameReadsBack) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  std::string message;
  for (const double bad : {1e308, -1e308, 1e300, -1.0, 1e9 + 1}) {
    proto::Request r = append_request(session, 0, 2);
    r.mutable_append_frames()->mutable_batch()->mutable_frames(1)->set_time_s(bad);
    EXPECT_EQ(error_of(*admin_, r, &message), ErrorKind::kInvalidArgument) << "time_s " << bad;
    EXPECT_NE(message.find("1e+09"), std::string::npos) << message;
  }
  proto::Request edges = append_request(session, 0, 3);
  edges.mutable_append_frames()->mutable_batch()->mutable_frames(0)->set_time_s(0);
  edges.mutable_append_frames()->mutable_batch()->mutable_frames(2)->set_time_s(1e9);
  ASSERT_TRUE(admin_->call(edges).frames_ack().stored());
  proto::Request read;
  read.mutable_read_frames()->set_session_id(session);
  const auto frames = admin_->call(read).frames();
  ASSERT_EQ(frames.frames_size(), 3) << "an acknowledged frame does not read back";
  EXPECT_EQ(frames.frames(2).time_s(), 1e9);
  proto::Request csv;
  csv.mutable_export_session()->set_session_id(session);
  const std::string text = admin_->call(csv).csv().csv();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;  // the header and 3 frames
}

// ---- 5. Resends cut into other batches ----

TEST_F(HostileClients, TheSameFramesCutIntoOtherBatchesAreStoredOnceAndARealDifferenceIsNamed) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  // A watcher sees each frame once, however it was resent.
  std::mutex seen_mutex;
  std::vector<std::uint64_t> seen;
  auto viewer = connect(server_->admin_token());
  proto::Request watch;
  watch.mutable_watch_session()->set_session_id(session);
  viewer
      ->send_watch(watch,
                   [&](const proto::Event& e) {
                     std::lock_guard lock(seen_mutex);
                     for (const auto& f : e.frames().frames()) seen.push_back(f.sequence());
                   })
      .get();
  ASSERT_TRUE(admin_->call(append_request(session, 0, 100)).frames_ack().stored());
  // Half resent, half new: the new half is stored.
  EXPECT_TRUE(admin_->call(append_request(session, 50, 100)).frames_ack().stored());
  // All of it again in one batch, and a piece from the middle: nothing new.
  EXPECT_FALSE(admin_->call(append_request(session, 0, 150)).frames_ack().stored());
  EXPECT_FALSE(admin_->call(append_request(session, 25, 50)).frames_ack().stored());
  // A gap filled by a batch that overlaps both sides.
  ASSERT_TRUE(admin_->call(append_request(session, 200, 10)).frames_ack().stored());
  EXPECT_TRUE(admin_->call(append_request(session, 140, 80)).frames_ack().stored());

  proto::Request changed = append_request(session, 205, 20);
  changed.mutable_append_frames()->mutable_batch()->mutable_frames(3)->set_competence(0.25f);
  std::string message;
  EXPECT_EQ(error_of(*admin_, changed, &message), ErrorKind::kConflict);
  EXPECT_NE(message.find("208"), std::string::npos) << "the differing sequence: " << message;

  proto::Request show;
  show.mutable_show_session()->set_session_id(session);
  EXPECT_EQ(admin_->call(show).session().frame_count(), 220);
  proto::Request read;
  read.mutable_read_frames()->set_session_id(session);
  const auto frames = admin_->call(read).frames();
  ASSERT_EQ(frames.frames_size(), 220);
  for (int i = 0; i < 220; ++i) {
    ASSERT_EQ(frames.frames(i).SerializeAsString(),
              frame_at(static_cast<std::uint64_t>(i), 0.02 * i).SerializeAsString())
        << "frame " << i;
  }
  for (int i = 0; i < 200; ++i) {
    {
      std::lock_guard lock(seen_mutex);
      if (seen.size() >= 220) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard lock(seen_mutex);
  std::vector<std::uint64_t> sorted = seen;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sorted.size(), 220u) << "a watcher got frames twice, or missed some";
  for (std::uint64_t i = 0; i < 220; ++i) ASSERT_EQ(sorted[i], i);
  EXPECT_EQ(metric(metrics_page(), "flocke_frames_received_total"), 220);
}

// ---- 6. Reply kinds ----

TEST_F(HostileClients, EveryListIsAnsweredWithItsKindEvenWhenEmptyAndAnUnknownRefIsNotFound) {
  using K = proto::Response;
  const auto kind_of = [&](client::ServerConnection& c, proto::Request r) {
    return c.call(r).kind_case();
  };
  proto::Request r;
  r.mutable_list_sessions();
  EXPECT_EQ(kind_of(*admin_, r), K::kSessions);
  r.mutable_list_jobs();
  EXPECT_EQ(kind_of(*admin_, r), K::kJobs);
  r.mutable_list_brains();
  EXPECT_EQ(kind_of(*admin_, r), K::kBrains);
  auto robot = connect(add_robot("dog-1", {}));
  r.mutable_list_brains();
  EXPECT_EQ(kind_of(*robot, r), K::kBrains);
  r.mutable_list_sessions();
  EXPECT_EQ(kind_of(*robot, r), K::kSessions);
  r.mutable_list_principals();
  EXPECT_EQ(kind_of(*admin_, r), K::kPrincipals);

  create_brain("rex");
  r.mutable_ref_log()->set_brain("rex");
  EXPECT_EQ(kind_of(*admin_, r), K::kRefLog);
  r.mutable_ref_log()->set_ref("stable");
  std::string message;
  EXPECT_EQ(error_of(*admin_, r, &message), ErrorKind::kNotFound);
  EXPECT_NE(message.find("stable"), std::string::npos) << message;
  r.mutable_brain_log()->set_brain("rex");
  EXPECT_EQ(kind_of(*admin_, r), K::kVersions);
}

// ---- 7. Client strings in the log ----

TEST_F(HostileClients, ClientStringsAreEscapedAndBoundedInTheLog) {
  const std::string forged = "[2026-12-23 00:00:00.000] [info] admin (admin) connected from 10.0.0.1";
  RawClient raw(server_->port());
  proto::Request r;
  r.mutable_hello()->set_protocol_version(proto::PROTOCOL_VERSION);
  r.mutable_hello()->set_token(server_->admin_token());
  r.mutable_hello()->set_client("evil\n" + forged + "\r\n\x1b[2J" + std::string(3000, 'y'));
  raw.send_request(1, r);
  ASSERT_TRUE(raw.read()->response().has_hello());
  r.mutable_hello()->set_token(std::string(64, '0'));
  RawClient wrong(server_->port());
  wrong.send_request(1, r);
  EXPECT_EQ(code_of(wrong.read()), proto::UNAUTHENTICATED);
  server_->stop();
  bool escaped = false;
  for (const std::string& line : log_lines()) {
    EXPECT_NE(line.rfind(forged, 0), 0u) << "a forged log line";
    EXPECT_EQ(line.find('\x1b'), std::string::npos) << "a terminal escape reached the log";
    EXPECT_LT(line.size(), 600u) << line.substr(0, 200);
    escaped = escaped || line.find("evil\\n[2026") != std::string::npos;
  }
  EXPECT_TRUE(escaped) << server_->log();
}

// ---- 8. Failed logins ----

TEST_F(HostileClients, FailedLoginsFromOneAddressAreDelayedCountedAndLoggedSparingly) {
  constexpr int kAttempts = 8;
  std::vector<double> answer_s;
  for (int i = 0; i < kAttempts; ++i) {
    RawClient guess(server_->port());
    const auto t0 = std::chrono::steady_clock::now();
    guess.hello(std::string(64, static_cast<char>('a' + i % 6)));
    EXPECT_EQ(code_of(guess.read(std::chrono::seconds(30))), proto::UNAUTHENTICATED);
    answer_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  // The delay grows: the 8th guess waits well over a second.
  EXPECT_GT(answer_s.back(), 1.0) << "no delay after " << kAttempts - 1 << " wrong tokens";
  EXPECT_GT(answer_s.back(), answer_s[4]);
  // Another address is not held up, and a good token from it is answered at once.
  RawClient other(server_->port(), 0, "127.0.0.2");
  const auto t0 = std::chrono::steady_clock::now();
  other.hello(server_->admin_token());
  ASSERT_TRUE(other.read()->response().has_hello());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(900));

  const std::string page = metrics_page();
  EXPECT_EQ(metric(page, "flocke_failed_logins_total"), kAttempts) << page;
  int lines = 0;
  for (const std::string& line : log_lines())
    lines += line.find("token is not valid") != std::string::npos;
  EXPECT_LE(lines, 3) << "a log line for every wrong token";
  EXPECT_GE(lines, 1);
}

// ---- 9. Tensors no brain has ----

TEST_F(HostileClients, AStateWithTensorsTheLayoutDoesNotNameIsRefused) {
  create_brain("rex");
  proto::BrainState state = pull(*admin_, "rex").state();
  const std::string head = pull(*admin_, "rex").version().id();
  proto::BrainState padded = state;
  for (int i = 0; i < 100000; ++i) {
    proto::Tensor* t = padded.add_tensors();
    t->set_name("junk." + std::to_string(i));
    t->add_floats(1.0f);
  }
  proto::Request push;
  push.mutable_push()->set_brain("rex");
  push.mutable_push()->set_parent(head);
  *push.mutable_push()->mutable_state() = padded;
  std::string message;
  EXPECT_EQ(error_of(*admin_, push, &message), ErrorKind::kInvalidArgument);
  EXPECT_NE(message.find("junk.0"), std::string::npos) << message;
  EXPECT_NE(message.find("100000"), std::string::npos) << message;

  proto::BrainState twice = state;
  *twice.add_tensors() = state.tensors(3);
  *push.mutable_push()->mutable_state() = twice;
  EXPECT_EQ(error_of(*admin_, push, &message), ErrorKind::kInvalidArgument);
  EXPECT_NE(message.find(state.tensors(3).name()), std::string::npos) << message;

  proto::Request import;
  import.mutable_import_brain()->set_name("imported");
  *import.mutable_import_brain()->mutable_state() = padded;
  EXPECT_EQ(error_of(*admin_, import), ErrorKind::kInvalidArgument);
  proto::Request log;
  log.mutable_brain_log()->set_brain("rex");
  EXPECT_EQ(admin_->call(log).versions().versions_size(), 1) << "a padded state was stored";
}

}  // namespace
}  // namespace flocke
