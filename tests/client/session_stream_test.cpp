// A robot's session over a link that fails: the server killed (SIGKILL) mid-session and
// restarted, shut down gracefully, or away while the robot itself restarts. Every frame
// ends up stored exactly once, and the learnt brain is pushed.
#include "client/lib/session_stream.h"

#include <gtest/gtest.h>

#include <set>
#include <thread>

#include "core/brain.h"
#include "core/brain_state.h"
#include "server_process.h"

namespace flocke::client {
namespace {

using testing::ServerProcess;

proto::Frame frame_at(std::uint64_t sequence) {
  proto::Frame f;
  f.set_sequence(sequence);
  f.set_time_s(0.005 * static_cast<double>(sequence + 1));
  for (int j = 0; j < 12; ++j) {
    f.add_joint_angle_rad(0.001f * static_cast<float>(sequence % 100));
    f.add_command(0.0f);
  }
  return f;
}

class LinkLoss : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_folder("link");
    std::filesystem::create_directories(dir_ / "data");
    server_.emplace(dir_ / "data");
    admin_ = admin_connection();
    proto::Request create;
    create.mutable_create_brain()->set_name("rex");
    create.mutable_create_brain()->set_body("freenove");
    head_ = admin_->call(create).brain().head().id();
    proto::Request robot;
    robot.mutable_add_principal()->set_name("dog-1");
    robot.mutable_add_principal()->set_kind("robot");
    robot_token_ = admin_->call(robot).token().token();
    proto::Request grant;
    grant.mutable_grant()->set_name("dog-1");
    grant.mutable_grant()->set_brain("rex");
    admin_->call(grant);
  }
  void TearDown() override {
    admin_.reset();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::unique_ptr<ServerConnection> admin_connection() {
    ConnectOptions o;
    o.server = server_->address();
    o.token = server_->admin_token();
    return ServerConnection::open(o);
  }
  SessionOptions options() {
    SessionOptions o;
    o.connect.server = server_->address();
    o.connect.token = robot_token_;
    o.connect.connect_timeout = std::chrono::milliseconds(500);
    o.connect.backoff_initial = std::chrono::milliseconds(20);
    o.connect.backoff_max = std::chrono::milliseconds(200);
    o.brain = "rex";
    o.kind = "hardware";
    o.spool_dir = dir_ / "spool";
    o.frames_per_batch = 25;
    o.window = 8;
    return o;
  }
  // The stored frames' sequence numbers, each must appear once, in order.
  void expect_frames_stored_once(std::int64_t session, std::uint64_t count) {
    auto admin = admin_connection();
    proto::Request show;
    show.mutable_show_session()->set_session_id(session);
    EXPECT_EQ(admin->call(show).session().frame_count(), static_cast<std::int64_t>(count));
    proto::Request csv;
    csv.mutable_export_session()->set_session_id(session);
    const std::string text = admin->call(csv).csv().csv();
    std::istringstream lines(text);
    std::string line;
    std::getline(lines, line);  // header
    std::uint64_t expected = 0;
    while (std::getline(lines, line)) {
      ASSERT_EQ(std::stoull(line.substr(0, line.find(','))), expected) << "a frame lost or doubled";
      ++expected;
    }
    EXPECT_EQ(expected, count);
  }
  proto::BrainState learned() {
    Brain brain(BrainConfig{});
    proto::BrainState s = save_brain_state(brain);
    s.mutable_counters()->set_total_steps(4242);
    return s;
  }

  std::filesystem::path dir_;
  std::optional<ServerProcess> server_;
  std::unique_ptr<ServerConnection> admin_;
  std::string head_;
  std::string robot_token_;
};

TEST_F(LinkLoss, AServerKilledMidSessionAndRestartedGetsEveryFrameOnce) {
  auto stream = SessionStream::start(options());
  admin_.reset();
  constexpr std::uint64_t kFrames = 3000;
  for (std::uint64_t i = 0; i < kFrames; ++i) {
    stream->add(frame_at(i));
    if (i == 1000) server_->kill_now();  // batches in flight, unacked, lost with the process
    if (i == 1800) server_->restart();
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  const SessionEnd end =
      stream->finish(learned(), R"({"distance_m": 1.0})", std::chrono::seconds(30));
  EXPECT_EQ(end.frames_stored, static_cast<std::int64_t>(kFrames));
  EXPECT_EQ(end.ref, "head");
  const SessionStats stats = stream->stats();
  EXPECT_GE(stats.reconnects, 1u);
  EXPECT_EQ(stats.batches_acked, kFrames / 25);
  expect_frames_stored_once(stream->id(), kFrames);
  EXPECT_FALSE(std::filesystem::exists(stream->folder())) << "the spool outlived the session";
}

TEST_F(LinkLoss, AGracefulShutdownInterruptsTheSessionAndTheRobotResumesIt) {
  auto stream = SessionStream::start(options());
  admin_.reset();
  for (std::uint64_t i = 0; i < 500; ++i) stream->add(frame_at(i));
  for (int i = 0; i < 500 && stream->stats().batches_acked < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->stop(), 0);  // SIGTERM
  EXPECT_NE(server_->log().find("1 live sessions marked interrupted"), std::string::npos)
      << server_->log();
  for (std::uint64_t i = 500; i < 1000; ++i) stream->add(frame_at(i));  // spooled meanwhile
  server_->restart();
  {
    auto admin = admin_connection();
    proto::Request show;
    show.mutable_show_session()->set_session_id(stream->id());
    const std::string status = admin->call(show).session().status();
    EXPECT_TRUE(status == "interrupted" || status == "live") << status;
  }
  const SessionEnd end = stream->finish(learned(), "{}", std::chrono::seconds(30));
  EXPECT_EQ(end.frames_stored, 1000);
  expect_frames_stored_once(stream->id(), 1000);
}

TEST_F(LinkLoss, ARobotRestartedWhileTheServerIsAwayFinishesItsSessionFromTheSpool) {
  std::int64_t id = 0;
  {
    auto stream = SessionStream::start(options());
    id = stream->id();
    server_->kill_now();
    for (std::uint64_t i = 0; i < 400; ++i) stream->add(frame_at(i));
    EXPECT_THROW(stream->finish(learned(), R"({"early": true})", std::chrono::milliseconds(300)),
                 Error);
  }  // the robot process ends here: only the spool is left
  const auto left = SessionStream::unfinished(dir_ / "spool");
  ASSERT_EQ(left.size(), 1u);
  server_->restart();
  auto recovered = SessionStream::recover(options(), left[0]);
  EXPECT_EQ(recovered->id(), id);
  ASSERT_TRUE(recovered->has_spooled_end());
  const SessionEnd end = recovered->finish_spooled(std::chrono::seconds(30));
  EXPECT_EQ(end.frames_stored, 400);
  expect_frames_stored_once(id, 400);
  auto admin = admin_connection();
  proto::Request pull;
  pull.mutable_pull()->set_brain("rex");
  const proto::Pulled head = admin->call(pull).pulled();
  EXPECT_EQ(head.version().id(), end.version);
  EXPECT_EQ(head.state().counters().total_steps(), 4242u) << "the learnt brain was not pushed";
  EXPECT_TRUE(SessionStream::unfinished(dir_ / "spool").empty());
}

}  // namespace
}  // namespace flocke::client
