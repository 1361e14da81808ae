// The typed client API against a real flocke-server: each verb's answer is what the store
// then holds (a push seen by pull and log, frames appended seen by read_frames and the
// CSV), and the server's refusals come back as flocke::Error of their kind.
#include "client/lib/registry.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <optional>
#include <sstream>

#include "core/brain.h"
#include "core/brain_state.h"
#include "server_process.h"

namespace flocke::client {
namespace {

using testing::ServerProcess;

class RegistryApi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_folder("registry");
    std::filesystem::create_directories(dir_ / "data");
    server_.emplace(dir_ / "data");
    admin_.emplace(connect(server_->admin_token()));
  }
  void TearDown() override {
    admin_.reset();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  Registry connect(const std::string& token) {
    ConnectOptions o;
    o.server = server_->address();
    o.token = token;
    return Registry::connect(o);
  }
  // The kind of the flocke::Error `call` throws, or nullopt if it throws none.
  template <class Call>
  static std::optional<ErrorKind> error_kind_of(Call&& call) {
    try {
      call();
    } catch (const Error& e) {
      return e.kind();
    }
    return std::nullopt;
  }

  std::filesystem::path dir_;
  std::optional<ServerProcess> server_;
  std::optional<Registry> admin_;
};

TEST_F(RegistryApi, APushIsWhatPullLogDiffAndTheRefsThenSee) {
  Registry& r = *admin_;
  const proto::Brain made = r.create_brain(NewBrain("rex"));
  EXPECT_EQ(made.name(), "rex");
  ASSERT_FALSE(made.head().id().empty());
  proto::Pulled first = r.pull("rex");
  EXPECT_EQ(first.version().id(), made.head().id());

  proto::BrainState learnt = first.state();
  learnt.mutable_counters()->set_total_steps(777);
  Push push("rex", learnt, first.version().id());
  push.message = "learnt";
  const proto::Pushed pushed = r.push(push);
  EXPECT_EQ(r.brain("rex").head().id(), pushed.version().id());
  EXPECT_EQ(r.pull("rex").state().SerializeAsString(), learnt.SerializeAsString());
  const proto::VersionList versions = r.log("rex");
  ASSERT_EQ(versions.versions_size(), 2);
  EXPECT_EQ(versions.versions(0).id(), pushed.version().id());
  EXPECT_EQ(versions.versions(0).message(), "learnt");
  EXPECT_EQ(r.diff("rex", first.version().id(), pushed.version().id()).to(),
            pushed.version().id());

  EXPECT_EQ(r.tag("rex", "good", first.version().id()).version(), first.version().id());
  EXPECT_EQ(r.pull("rex", "good").version().id(), first.version().id());
  EXPECT_EQ(r.rollback("rex", "good", "", "test").version(), first.version().id());
  EXPECT_EQ(r.brain("rex").head().id(), first.version().id());
  EXPECT_EQ(r.undo("rex").version(), pushed.version().id());
  EXPECT_GE(r.ref_log("rex").moves_size(), 3);  // pushed, rolled back, undone
  ASSERT_EQ(r.brains().brains_size(), 1);

  r.delete_brain("rex");
  EXPECT_EQ(r.brains().brains_size(), 0);
}

TEST_F(RegistryApi, FramesAppendedAreWhatReadFramesTheCsvAndTheSessionListSee) {
  Registry& r = *admin_;
  r.create_brain(NewBrain("rex"));
  NewSession start("rex");
  start.with_state = true;
  const proto::SessionStarted started = r.start_session(start);
  const std::int64_t id = started.session().id();
  EXPECT_GT(started.state().tensors_size(), 0) << "with_state brought no state";
  constexpr int kFrames = 12000;  // more than one page of read_frames
  for (int first = 0; first < kFrames; first += 100) {
    proto::FrameBatch batch;
    batch.set_first_sequence(static_cast<std::uint64_t>(first));
    for (int i = first; i < first + 100; ++i) {
      auto* f = batch.add_frames();
      f->set_sequence(static_cast<std::uint64_t>(i));
      f->set_time_s(0.02 * (i + 1));
      f->set_competence(static_cast<float>(i) / kFrames);
    }
    const proto::FramesAck ack = r.append_frames(id, batch);
    EXPECT_EQ(ack.frame_count(), 100u);
    EXPECT_TRUE(ack.stored());
  }
  SessionQuery live;
  live.brain = "rex";
  live.live_only = true;
  EXPECT_EQ(r.sessions(live).sessions_size(), 1);
  EndSession end(id);
  end.summary_json = R"({"note":"test"})";
  EXPECT_EQ(r.end_session(end).status(), "ended");
  EXPECT_EQ(r.sessions(live).sessions_size(), 0) << "an ended session listed as live";
  EXPECT_EQ(r.sessions().sessions_size(), 1);
  EXPECT_EQ(r.session(id).frame_count(), kFrames);

  std::uint64_t expected = 0;
  r.every_frame(id, [&](const proto::Frame& f) {
    ASSERT_EQ(f.sequence(), expected);
    EXPECT_EQ(f.competence(), static_cast<float>(expected) / kFrames);
    ++expected;
  });
  EXPECT_EQ(expected, static_cast<std::uint64_t>(kFrames));
  std::istringstream csv(r.export_csv(id));
  std::string line;
  int rows = -1;  // the header
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, kFrames);
  const proto::Series series = r.series(id, 100, {"competence"});
  EXPECT_EQ(series.columns_size(), 1);
}

TEST_F(RegistryApi, PrincipalsAndGrantsDecideWhatATokenMayDo) {
  Registry& r = *admin_;
  r.create_brain(NewBrain("rex"));
  r.create_brain(NewBrain("max"));
  const std::string robot_token = r.add_principal("dog-1", "robot");
  const std::string viewer_token = r.add_principal("ann", "user", "viewer");
  r.grant("dog-1", "rex");
  EXPECT_EQ(r.principals().principals_size(), 3);  // admin, dog-1, ann
  EXPECT_EQ(r.robots().robots_size(), 1);

  Registry robot = connect(robot_token);
  EXPECT_EQ(robot.hello().principal(), "dog-1");
  EXPECT_NO_THROW(robot.pull("rex"));
  EXPECT_EQ(error_kind_of([&] { robot.pull("max"); }), ErrorKind::kPermissionDenied);
  Registry viewer = connect(viewer_token);
  EXPECT_EQ(error_kind_of([&] { viewer.create_brain(NewBrain("mine")); }),
            ErrorKind::kPermissionDenied);
  EXPECT_EQ(viewer.brains().brains_size(), 2);

  r.revoke("dog-1", "rex");
  EXPECT_EQ(error_kind_of([&] { robot.pull("rex"); }), ErrorKind::kPermissionDenied);
  const std::string rotated = r.rotate_token("dog-1");
  EXPECT_NE(rotated, robot_token);
  EXPECT_EQ(error_kind_of([&] { connect(robot_token); }), ErrorKind::kUnauthenticated);
  r.remove_principal("dog-1");
  EXPECT_EQ(error_kind_of([&] { connect(rotated); }), ErrorKind::kUnauthenticated);
}

TEST_F(RegistryApi, TheServersRefusalsComeBackAsErrorsOfTheirKind) {
  Registry& r = *admin_;
  r.ping();
  EXPECT_GE(r.server_status().uptime_s(), 0.0);
  EXPECT_EQ(error_kind_of([&] { r.brain("nobody"); }), ErrorKind::kNotFound);
  r.create_brain(NewBrain("rex"));
  EXPECT_EQ(error_kind_of([&] { r.create_brain(NewBrain("rex")); }), ErrorKind::kConflict);
  EXPECT_EQ(error_kind_of([&] { r.create_brain(NewBrain("bad name!")); }),
            ErrorKind::kInvalidArgument);
  EXPECT_EQ(error_kind_of([&] { r.push(Push("rex", proto::BrainState(), "")); }),
            ErrorKind::kInvalidArgument);
  EXPECT_EQ(error_kind_of([&] { r.session(424242); }), ErrorKind::kNotFound);
  EXPECT_EQ(error_kind_of([&] { r.job(424242); }), ErrorKind::kNotFound);
}

// An address the resolver would bend (a port modulo 65536, a service name) is refused as
// it is written, before any connection is tried.
TEST(RegistryAddress, APortOutsideOneTo65535IsAnInvalidArgumentNamingTheAddress) {
  for (const char* address : {"127.0.0.1:99999", "127.0.0.1:0", "127.0.0.1:http", "127.0.0.1:-1"}) {
    ConnectOptions o;
    o.server = address;
    o.token = "x";
    try {
      Registry::connect(o);
      ADD_FAILURE() << address << " was taken";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument) << address << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(address), std::string::npos) << e.what();
    }
  }
}

// A live session's frames reach a watcher on another link as they are appended, and a
// job's progress reaches its watcher until the job ends.
TEST_F(RegistryApi, AWatcherGetsALiveSessionsFramesAndAJobsProgressToItsEnd) {
  Registry& r = *admin_;
  r.create_brain(NewBrain("rex"));
  const std::int64_t id = r.start_session(NewSession("rex")).session().id();
  Registry watcher = connect(server_->admin_token());
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t frames_seen = 0;
  EXPECT_EQ(watcher.watch_session(id, [&](const proto::Event& e) {
                  std::lock_guard lock(m);
                  if (e.has_frames()) frames_seen += static_cast<std::uint64_t>(e.frames().frames_size());
                  cv.notify_all();
                }).id(),
            id);
  proto::FrameBatch batch;
  for (int i = 0; i < 10; ++i) {
    auto* f = batch.add_frames();
    f->set_sequence(static_cast<std::uint64_t>(i));
    f->set_time_s(0.02 * (i + 1));
  }
  r.append_frames(id, batch);
  {
    std::unique_lock lock(m);
    EXPECT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return frames_seen == 10; }))
        << frames_seen << " frames seen";
  }
  r.end_session(EndSession(id));

  const proto::Job job = r.submit_job(JobSpec("rex", 200));
  EXPECT_EQ(r.jobs().jobs_size(), 1);
  bool ended = false;
  std::string last_status;
  watcher.watch_job(job.id(), [&](const proto::Event& e) {
    std::lock_guard lock(m);
    if (e.has_job_progress()) last_status = e.job_progress().status();
    if (e.has_watch_ended()) ended = true;
    cv.notify_all();
  });
  {
    std::unique_lock lock(m);
    EXPECT_TRUE(cv.wait_for(lock, std::chrono::seconds(120), [&] { return ended; }));
    EXPECT_EQ(last_status, "succeeded");
  }
  const proto::Job done = r.job(job.id());
  EXPECT_EQ(done.status(), "succeeded");
  EXPECT_EQ(r.brain("rex").head().id(), done.result_version());
  EXPECT_TRUE(r.replay(done.session_id()).bit_exact());

  const proto::Job queued = r.submit_job(JobSpec("rex", 100000));
  EXPECT_EQ(r.cancel_job(queued.id()).status(), "cancelled");
}

}  // namespace
}  // namespace flocke::client
