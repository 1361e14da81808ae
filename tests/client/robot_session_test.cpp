// flocke-robot's sessions against a real flocke-server and the real MuJoCo body: the
// persistence the A/B experiment rests on, conflicts, link loss, remote stops, offline
// sessions and their upload, replay, and the commands people type.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <thread>

#include "client/flocke-robot/sim_backend.h"
#include "client/robot/robot_session.h"
#include "server_fixture.h"

namespace flocke::testing {
namespace {

using robot::RobotSessionOptions;
using robot::RobotSessionResult;
using robot::SimBackend;
using robot::StopFlag;

class RobotSession : public ServerTest {
 protected:
  RobotSessionOptions session(const std::string& brain, long steps, double rate_hz = 0.0) {
    RobotSessionOptions o;
    o.connect = options(server_->admin_token());
    o.connect.attempts = 2;
    o.brain = brain;
    o.loop.steps = steps;
    o.loop.rate_hz = rate_hz;
    o.autosave_every = std::chrono::seconds(0);
    o.spool_dir = dir_ / "spool";
    o.finish_deadline = std::chrono::seconds(30);
    return o;
  }
  RobotSessionResult run(const RobotSessionOptions& o, std::uint64_t seed = 1,
                         const std::string& scene = "flat", StopFlag* stop = nullptr) {
    SimBackend body("freenove", scene_from_name(scene), o.loop.steps, seed);
    StopFlag own{0};
    return robot::run_robot_session(body, o, stop ? *stop : own);
  }
  proto::Session show_session(std::int64_t id) {
    proto::Request r;
    r.mutable_show_session()->set_session_id(id);
    return admin_->call(r).session();
  }
  int versions_of_session(const std::string& brain, std::int64_t session) {
    proto::Request r;
    r.mutable_brain_log()->set_brain(brain);
    r.mutable_brain_log()->set_limit(1000);
    int n = 0;
    const proto::Response log = admin_->call(r);
    for (const auto& v : log.versions().versions()) n += v.session_id() == session;
    return n;
  }
  CommandResult flocke(std::vector<std::string> args) {
    args.insert(args.begin(), {FLOCKE_CLI_BINARY, "--server", server_->address(), "--token",
                               server_->admin_token()});
    return run_command(args, dir_);
  }
  // flocke-robot's argument list for a long session of rex at 500 Hz on this server.
  std::vector<std::string> long_session_args(std::vector<std::string> more = {}) {
    std::vector<std::string> args = {FLOCKE_ROBOT_BINARY,
                                     "--server",
                                     server_->address(),
                                     "--token",
                                     server_->admin_token(),
                                     "--spool",
                                     (dir_ / "spool").string(),
                                     "--brain",
                                     "rex",
                                     "--steps",
                                     "100000",
                                     "--rate",
                                     "500",
                                     "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  CommandResult flocke_robot(std::vector<std::string> args) {
    args.insert(args.begin(), {FLOCKE_ROBOT_BINARY, "--server", server_->address(), "--token",
                               server_->admin_token(), "--spool", (dir_ / "spool").string()});
    return run_command(args, dir_);
  }
};

// A fresh brain starts at competence 0 with 90 % CPG and earns 0.99 within a few thousand
// steps; the brain it pushed starts the next session at full competence with the CPG at its
// 40 % floor, and the steps and sessions are summed. Three seeds.
TEST_F(RobotSession, AFreshBrainEarnsCompetenceAndTheLoadedOneStartsWithIt) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const std::string brain = "dog" + std::to_string(seed);
    create_brain(brain);
    auto fresh = session(brain, 3500);
    fresh.fresh = true;
    fresh.brain_spec.fresh_seed = seed;
    fresh.push_branch = "trained";
    const auto a = run(fresh, seed);
    EXPECT_LT(a.figures.initial_competence, 0.01f) << seed;
    EXPECT_GE(a.figures.initial_cpg_weight, 0.89f) << seed;
    ASSERT_GT(a.figures.steps_to_competence, 0) << seed;
    EXPECT_LT(a.figures.steps_to_competence, 3500) << seed;
    EXPECT_EQ(a.after.total_steps, 3500u);
    EXPECT_EQ(a.after.session_count, 1u);
    EXPECT_TRUE(show_session(a.session_id).start_version().empty());

    auto loaded = session(brain, 500);
    loaded.start_spec = "trained";
    loaded.push_branch = "trained";
    const auto b = run(loaded, seed);
    EXPECT_GE(b.figures.initial_competence, 0.99f) << seed;
    EXPECT_NEAR(b.figures.initial_cpg_weight, 0.40f, 0.005f) << seed;
    EXPECT_EQ(b.prior.total_steps, 3500u);
    EXPECT_EQ(b.after.total_steps, 4000u);
    EXPECT_EQ(b.after.session_count, 2u);
    EXPECT_EQ(show_session(b.session_id).start_version(), a.end_version);
    EXPECT_EQ(show_session(b.session_id).frame_count(), 500);
  }
}

// Two robots on one head: the first push takes head, the second keeps its learning as the
// branch <robot>/<session> and says so; head stays the first's.
TEST_F(RobotSession, TheSecondPushOnAMovedHeadIsKeptAsTheRobotsBranch) {
  create_brain("rex");
  auto o1 = session("rex", 400, 2000.0);
  o1.connect.token = add_robot("r1", {"rex"});
  auto o2 = session("rex", 1200, 2000.0);
  o2.connect.token = add_robot("r2", {"rex"});
  o2.spool_dir = dir_ / "spool2";
  RobotSessionResult first, second;
  std::thread t1([&] { first = run(o1, 1); });
  std::thread t2([&] { second = run(o2, 2); });
  t1.join();
  t2.join();
  EXPECT_EQ(first.ref, "head");
  EXPECT_FALSE(first.kept_as_branch);
  EXPECT_EQ(second.ref, "r2/" + std::to_string(second.session_id));
  EXPECT_TRUE(second.kept_as_branch);
  EXPECT_EQ(pull(*admin_, "rex").version().id(), first.end_version);
  EXPECT_EQ(pull(*admin_, "rex", second.ref).version().id(), second.end_version);
}

// The server killed and restarted during a session: the session completes with every frame
// stored once and the brain pushed once.
TEST_F(RobotSession, ASessionSurvivesTheServerBeingKilledAndRestarted) {
  create_brain("rex");
  auto o = session("rex", 1500, 1000.0);  // 1.5 s of wall time
  o.connect.backoff_initial = std::chrono::milliseconds(20);
  o.connect.backoff_max = std::chrono::milliseconds(100);
  RobotSessionResult r;
  std::thread robot([&] { r = run(o); });
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  server_->kill_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  server_->restart();
  robot.join();
  admin_ = connect(server_->admin_token());
  ASSERT_FALSE(r.spooled);
  EXPECT_EQ(r.figures.steps, 1500);
  const auto s = show_session(r.session_id);
  EXPECT_EQ(s.status(), "ended");
  EXPECT_EQ(s.frame_count(), 1500);
  EXPECT_EQ(s.end_version(), r.end_version);
  EXPECT_EQ(versions_of_session("rex", r.session_id), 1);
  // The frames resent after the restart are the ones recorded: the session replays exactly.
  const auto replay = flocke({"--json", "session", "replay", std::to_string(r.session_id)});
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
  const auto report = nlohmann::json::parse(replay.out);
  EXPECT_EQ(report["steps"], 1500);
  EXPECT_TRUE(report["first_differing_step"].is_null());
  EXPECT_EQ(report["end_state_matches"], true);
}

// Autosave pushes the brain during the session without ending it, each on the last; the
// end's push grows from the last autosave, and the session still replays exactly (saving
// changes nothing in the brain).
TEST_F(RobotSession, AutosavePushesDuringTheSessionAndTheEndGrowsFromTheLast) {
  create_brain("rex");
  auto o = session("rex", 2600, 1000.0);  // 2.6 s
  o.autosave_every = std::chrono::seconds(1);
  const auto r = run(o);
  ASSERT_EQ(r.ref, "head");
  proto::Request log;
  log.mutable_brain_log()->set_brain("rex");
  log.mutable_brain_log()->set_limit(100);
  const proto::Response versions = admin_->call(log);
  std::vector<proto::Version> saves;
  for (const auto& v : versions.versions().versions())
    if (v.message().rfind("autosave at step", 0) == 0) saves.push_back(v);
  ASSERT_GE(saves.size(), 1u);
  ASSERT_LE(saves.size(), 3u);
  EXPECT_EQ(versions.versions().versions(0).id(), r.end_version);  // newest first
  ASSERT_EQ(versions.versions().versions(0).parents_size(), 1);
  EXPECT_EQ(versions.versions().versions(0).parents(0), saves.front().id());
  for (const auto& v : saves) EXPECT_EQ(v.session_id(), r.session_id);
  const auto replay = flocke({"session", "replay", std::to_string(r.session_id)});
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
}

// An admin's `flocke session stop`: the robot stops its loop early, stands, pushes and
// ends the session, saying it was stopped.
TEST_F(RobotSession, ARemoteStopEndsTheSessionWithItsBrainPushed) {
  create_brain("rex");
  auto o = session("rex", 100000, 1000.0);  // 100 s unless stopped
  RobotSessionResult r;
  std::thread robot([&] { r = run(o); });
  std::int64_t id = 0;
  for (int i = 0; i < 200 && id == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    proto::Request list;
    list.mutable_list_sessions()->set_live_only(true);
    const proto::SessionList sessions = admin_->call(list).sessions();
    if (sessions.sessions_size() > 0) id = sessions.sessions(0).id();
  }
  ASSERT_NE(id, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto stop = flocke({"session", "stop", std::to_string(id)});
  EXPECT_EQ(stop.status, 0) << stop.err;
  robot.join();
  EXPECT_EQ(r.figures.end, robot::LoopEnd::kStopped);
  EXPECT_LT(r.figures.steps, 100000);
  const auto s = show_session(id);
  EXPECT_EQ(s.status(), "ended");
  EXPECT_EQ(s.frame_count(), r.figures.steps);
  EXPECT_EQ(s.end_version(), r.end_version);
  EXPECT_EQ(nlohmann::json::parse(s.summary_json())["end"], "stopped");
}

// Offline sessions keep their frames and brain in a folder; sync uploads them as normal
// sessions, chained version on version, and a second sync uploads nothing.
TEST_F(RobotSession, OfflineSessionsAreUploadedOnceBySync) {
  create_brain("rex");
  const auto offline = dir_ / "offline";
  const auto pulled = flocke_robot({"--brain", "rex", "pull", offline.string()});
  ASSERT_EQ(pulled.status, 0) << pulled.err;
  for (int i = 0; i < 2; ++i) {
    const auto run =
        flocke_robot({"--offline", offline.string(), "--steps", "400", "--rate", "0", "--quiet"});
    ASSERT_EQ(run.status, 0) << run.err;
  }
  const auto sync = flocke_robot({"--brain", "rex", "sync", offline.string()});
  ASSERT_EQ(sync.status, 0) << sync.err;
  EXPECT_NE(sync.out.find("2 session(s) uploaded, 0 uploaded before"), std::string::npos)
      << sync.out;
  const auto again = flocke_robot({"--brain", "rex", "sync", offline.string()});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("0 session(s) uploaded, 2 uploaded before"), std::string::npos)
      << again.out;
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  const proto::SessionList sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 2);
  // Newest first: the second started on the first's pushed brain, which head now follows.
  EXPECT_EQ(sessions.sessions(0).start_version(), sessions.sessions(1).end_version());
  EXPECT_EQ(pull(*admin_, "rex").version().id(), sessions.sessions(0).end_version());
  EXPECT_EQ(pull(*admin_, "rex").state().counters().total_steps(), 800u);
  for (const auto& s : sessions.sessions()) EXPECT_EQ(s.frame_count(), 400);
}

// A body lying on its side (a robot knocked over that nobody picks up): the real MuJoCo
// body underneath, the IMU of a fallen robot on top.
class KnockedOverBackend : public SimBackend {
 public:
  using SimBackend::SimBackend;
  void read(long step, Sensors& sensors) override {
    SimBackend::read(step, sensors);
    sensors.roll_rad = 1.57f;
    sensors.upright = 0.0f;
    sensors.fallen = true;
  }
};

// A bad session lowers competence; `flocke brain rollback NAME` puts head back on the
// version before it and the next session starts from there; `flocke brain undo` takes the
// rollback back.
TEST_F(RobotSession, RollbackUndoesABadSessionAndTheNextStartsFromTheGoodBrain) {
  create_brain("rex");
  auto train = session("rex", 3000);
  train.start_spec = "head";
  const auto good = run(train);
  ASSERT_EQ(good.ref, "head");
  ASSERT_GE(good.figures.final_competence, 0.99f);
  KnockedOverBackend knocked("freenove", SceneKind::kFlat, 400, 1);
  StopFlag stop{0};
  const auto bad = robot::run_robot_session(knocked, session("rex", 400), stop);
  ASSERT_EQ(bad.ref, "head");
  EXPECT_LT(bad.figures.final_competence, 0.5f);

  const auto rollback = flocke({"brain", "rollback", "rex"});
  ASSERT_EQ(rollback.status, 0) << rollback.err;
  EXPECT_EQ(pull(*admin_, "rex").version().id(), good.end_version);
  const auto undo = flocke({"brain", "undo", "rex"});
  ASSERT_EQ(undo.status, 0) << undo.err;
  EXPECT_EQ(pull(*admin_, "rex").version().id(), bad.end_version);
  ASSERT_EQ(flocke({"brain", "rollback", "rex"}).status, 0);

  const auto next = run(session("rex", 200));
  EXPECT_EQ(next.start_version, good.end_version);
  EXPECT_GE(next.figures.initial_competence, 0.99f);
  EXPECT_EQ(next.prior.total_steps, 3000u + 0u);  // the bad session's steps are not in it
  EXPECT_EQ(next.ref, "head");
}

// flocke-robot as a process, for signals.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* out = std::fopen(log.c_str(), "w");
    ::dup2(::fileno(out), 1);
    ::dup2(::fileno(out), 2);
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// SIGINT: the robot stops its loop, stands, pushes and ends the session (exit 0); a second
// SIGINT stops it at once, and what it could not send waits in the spool for the next run.
TEST_F(RobotSession, SigintStopsTheSessionAndASecondStopsItAtOnce) {
  create_brain("rex");
  const std::vector<std::string> args = long_session_args();
  const pid_t once = spawn(args, dir_ / "once.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(once, SIGINT);
  EXPECT_EQ(wait_for(once), 0) << read_text(dir_ / "once.log");
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  proto::SessionList sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 1);
  EXPECT_EQ(sessions.sessions(0).status(), "ended");
  EXPECT_GT(sessions.sessions(0).frame_count(), 100);
  EXPECT_EQ(nlohmann::json::parse(sessions.sessions(0).summary_json())["end"], "stopped");
  EXPECT_EQ(pull(*admin_, "rex").version().id(), sessions.sessions(0).end_version());

  const pid_t twice = spawn(args, dir_ / "twice.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(twice, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(twice, SIGINT);
  const int status = wait_for(twice);
  EXPECT_TRUE(status == 0 || status == 3) << status << read_text(dir_ / "twice.log");
  // Whatever was left, the next run sends first; then the session is ended with its brain.
  const auto next = flocke_robot({"--brain", "rex", "--steps", "10", "--rate", "0", "--quiet"});
  EXPECT_EQ(next.status, 0) << next.err;
  sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 3);
  const auto& stopped = sessions.sessions(1);
  EXPECT_EQ(stopped.status(), "ended");
  // The second SIGINT lands in the loop (at once) or while the brain is pushed.
  const std::string end = nlohmann::json::parse(stopped.summary_json())["end"];
  EXPECT_TRUE(end == "stopped" || end == "stopped at once") << end;
  EXPECT_EQ(static_cast<long>(stopped.frame_count()),
            nlohmann::json::parse(stopped.summary_json())["steps"].get<long>());
  EXPECT_FALSE(stopped.end_version().empty());
}

// Stopped at once while the server is away: no stand, a short wait, the end spooled; the
// next run sends the frames and pushes the brain, so nothing is lost.
TEST_F(RobotSession, AnImmediateStopSpoolsTheEndAndTheNextRunFinishesIt) {
  create_brain("rex");
  auto o = session("rex", 100000, 1000.0);
  StopFlag stop{0};
  RobotSessionResult r;
  std::thread robot([&] { r = run(o, 1, "flat", &stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  server_->kill_now();
  stop.store(2);
  robot.join();
  EXPECT_EQ(r.figures.end, robot::LoopEnd::kStoppedAtOnce);
  EXPECT_TRUE(r.spooled);
  server_->restart();
  admin_ = connect(server_->admin_token());
  EXPECT_EQ(robot::finish_unfinished_sessions(o), 1);
  const auto s = show_session(r.session_id);
  EXPECT_EQ(s.status(), "ended");
  EXPECT_EQ(s.frame_count(), r.figures.steps);
  EXPECT_FALSE(s.end_version().empty());
  EXPECT_EQ(pull(*admin_, "rex").version().id(), s.end_version());
  EXPECT_EQ(pull(*admin_, "rex").state().counters().total_steps(),
            static_cast<std::uint64_t>(r.figures.steps));
}

// A robot killed mid-session (SIGKILL, a power cut): its next run sends every frame it had
// spooled and ends that session as aborted, with no brain pushed; then runs its own.
TEST_F(RobotSession, AKilledRobotsSessionIsEndedAsAbortedByItsNextRun) {
  create_brain("rex");
  const std::string head = pull(*admin_, "rex").version().id();
  const pid_t robot = spawn(long_session_args(), dir_ / "killed.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(robot, SIGKILL);
  wait_for(robot);
  const auto next = flocke_robot({"--brain", "rex", "--steps", "10", "--rate", "0"});
  EXPECT_EQ(next.status, 0) << next.err;
  EXPECT_NE(next.err.find("ended as aborted"), std::string::npos) << next.err;
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  const proto::SessionList sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 2);
  const auto& killed = sessions.sessions(1);
  EXPECT_EQ(killed.status(), "aborted");
  EXPECT_GT(killed.frame_count(), 100);  // what it had spooled: batches of 50
  EXPECT_TRUE(killed.end_version().empty());
  EXPECT_EQ(sessions.sessions(0).start_version(), head);  // nothing was pushed by the killed one
}

// Two flocke-robots on one spool folder: the second leaves the first's live session alone
// (it is locked), runs its own, and the first ends normally with every frame.
TEST_F(RobotSession, ASecondRobotOnTheSameSpoolLeavesTheFirstsSessionAlone) {
  create_brain("rex");
  const std::vector<std::string> args = long_session_args({"--branch", "first"});
  const pid_t first = spawn(args, dir_ / "first.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto second = flocke_robot({"--brain", "rex", "--steps", "50", "--rate", "0"});
  EXPECT_EQ(second.status, 0) << second.err;
  EXPECT_NE(second.err.find("in use by another flocke-robot"), std::string::npos) << second.err;
  ::kill(first, SIGINT);
  EXPECT_EQ(wait_for(first), 0) << read_text(dir_ / "first.log");
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  const proto::SessionList sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 2);
  for (const auto& s : sessions.sessions()) {
    EXPECT_EQ(s.status(), "ended") << s.id();
    EXPECT_EQ(static_cast<long>(s.frame_count()),
              nlohmann::json::parse(s.summary_json())["steps"].get<long>());
  }
}

// A spooled session the server will not take back (an admin ended it meanwhile) is moved
// aside with a message, and blocks no later run.
TEST_F(RobotSession, ASpooledSessionTheServerRefusesIsMovedAsideAndTheNextRunGoesOn) {
  create_brain("rex");
  const pid_t robot = spawn(long_session_args(), dir_ / "killed.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ::kill(robot, SIGKILL);
  wait_for(robot);
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  const std::int64_t killed = admin_->call(list).sessions().sessions(0).id();
  proto::Request end;
  end.mutable_end_session()->set_session_id(killed);
  end.mutable_end_session()->set_aborted(true);
  admin_->call(end);
  auto next = flocke_robot({"--brain", "rex", "--steps", "20", "--rate", "0"});
  EXPECT_EQ(next.status, 0) << next.err;
  EXPECT_NE(next.err.find("moved to"), std::string::npos) << next.err;
  EXPECT_TRUE(
      std::filesystem::exists(dir_ / "spool" / "failed" / ("session-" + std::to_string(killed))));
  next = flocke_robot({"--brain", "rex", "--steps", "20", "--rate", "0"});
  EXPECT_EQ(next.status, 0) << next.err;
  EXPECT_EQ(next.err.find("moved to"), std::string::npos) << next.err;
}

// A slow rate still stops at once on SIGINT: the loop sleeps in slices.
TEST_F(RobotSession, ASlowLoopStopsPromptlyOnSigint) {
  create_brain("rex");
  const pid_t robot = spawn({FLOCKE_ROBOT_BINARY, "--server", server_->address(), "--token",
                             server_->admin_token(), "--spool", (dir_ / "spool").string(),
                             "--brain", "rex", "--steps", "100", "--rate", "0.1", "--quiet"},
                            dir_ / "slow.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto sent = std::chrono::steady_clock::now();
  ::kill(robot, SIGINT);
  EXPECT_EQ(wait_for(robot), 0) << read_text(dir_ / "slow.log");
  EXPECT_LT(std::chrono::steady_clock::now() - sent, std::chrono::seconds(5));
}

// An offline run killed mid-session is left out of the upload; the sessions after it are
// uploaded, on the version they really started from (the killed one changed no brain).
TEST_F(RobotSession, SyncLeavesOutAnOfflineSessionThatDidNotEnd) {
  create_brain("rex");
  const auto offline = dir_ / "offline";
  ASSERT_EQ(flocke_robot({"--brain", "rex", "pull", offline.string()}).status, 0);
  const std::string origin = pull(*admin_, "rex").version().id();
  const pid_t killed = spawn({FLOCKE_ROBOT_BINARY, "--offline", offline.string(), "--steps",
                              "100000", "--rate", "500", "--quiet"},
                             dir_ / "offline-killed.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  ::kill(killed, SIGKILL);
  wait_for(killed);
  ASSERT_EQ(
      flocke_robot({"--offline", offline.string(), "--steps", "300", "--rate", "0", "-q"}).status,
      0);
  const auto sync = flocke_robot({"--brain", "rex", "sync", offline.string()});
  ASSERT_EQ(sync.status, 0) << sync.err;
  EXPECT_NE(sync.out.find("1 session(s) uploaded"), std::string::npos) << sync.out;
  EXPECT_NE(sync.err.find("did not end"), std::string::npos) << sync.err;
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  const proto::SessionList sessions = admin_->call(list).sessions();
  ASSERT_EQ(sessions.sessions_size(), 1);
  EXPECT_EQ(sessions.sessions(0).start_version(), origin);
  EXPECT_EQ(sessions.sessions(0).frame_count(), 300);
  const auto replay = flocke({"session", "replay", std::to_string(sessions.sessions(0).id())});
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
}

// What people type wrong gets a message and exit status 2, and nothing reaches the server.
TEST_F(RobotSession, BadArgumentsAreRefusedWithAMessage) {
  create_brain("rex");
  const std::vector<std::vector<std::string>> bad = {
      {"--brain", "rex", "--rate", "nan"},
      {"--brain", "rex", "--rate", "-5"},
      {"--brain", "rex", "--duration", "soon"},
      {"--brain", "rex", "--duration", "10s", "--rate", "0"},
      {"--brain", "rex", "--duration", "10s", "--steps", "100"},
      {"--brain", "rex", "--backend", "toaster"},
      {"--brain", "rex", "--scene", "moon", "--steps", "10"},
      {"--brain", "rex", "--body", "go2", "--steps", "10"},
      {"--steps", "10"},
      {"--brain", "rex", "--rate", "0.01"},
      {"--brain", "rex", "--duration", "1e300h"},
      {"--brain", "rex", "--autosave", "nan"},
      {"--brain", "rex", "--autosave", "0.001"},
      {"--brain", "rex", "--branch", "Foo"},
      {"--brain", "rex", "--branch", "a//b"},
      {"--brain", "rex", "--branch", "head"},
  };
  for (const auto& args : bad) {
    const auto r = flocke_robot(args);
    EXPECT_EQ(r.status, 2) << args[args.size() - 2] << " " << args.back() << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
  }
  proto::Request list;
  list.mutable_list_sessions()->set_brain("rex");
  EXPECT_EQ(admin_->call(list).sessions().sessions_size(), 0);
}

// The A/B experiment in reduced form: prepared on an empty server, B starts trained, A and
// C fresh, and every arm's session is in the history, its brain on its own branch.
TEST_F(RobotSession, TheAbExperimentRunsOnAnEmptyServer) {
  const auto r = flocke({"--json", "ab", "--brain", "ab", "--prepare", "--prepare-sessions", "2",
                         "--prepare-steps", "2500", "--steps", "300", "--seeds", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto table = nlohmann::json::parse(r.out);
  for (const char* arm : {"A", "B", "C"}) {
    for (const char* key :
         {"initial_competence", "initial_cpg_weight", "steps_to_competence", "peak_firing_rate",
          "mean_da", "steps", "prior_steps", "prior_sessions", "after_steps", "after_sessions",
          "distance_first_2000_m", "falls_first_2000", "distance_m", "falls", "actor_share"})
      EXPECT_TRUE(table[arm].contains(key)) << arm << " " << key;
    EXPECT_EQ(table[arm]["sessions"].size(), 2u);
  }
  EXPECT_GE(table["B"]["initial_competence"].get<double>(), 0.99);
  EXPECT_NEAR(table["B"]["initial_cpg_weight"].get<double>(), 0.40, 0.005);
  EXPECT_LT(table["A"]["initial_competence"].get<double>(), 0.01);
  EXPECT_GE(table["A"]["initial_cpg_weight"].get<double>(), 0.89);
  EXPECT_EQ(table["B"]["prior_steps"].get<double>(), 5000);
  EXPECT_EQ(table["B"]["prior_sessions"].get<double>(), 2);
  EXPECT_EQ(table["B"]["after_steps"].get<double>(), 5300);
  EXPECT_EQ(table["C"]["prior_steps"].get<double>(), 0);
  EXPECT_GE(table["C"]["initial_competence"].get<double>(), 0.99);  // the gate it was given
  proto::Request list;
  list.mutable_list_sessions()->set_brain("ab");
  EXPECT_EQ(admin_->call(list).sessions().sessions_size(), 2 + 3 * 2);
  proto::Request log;
  log.mutable_brain_log()->set_brain("ab");
  log.mutable_brain_log()->set_limit(100);
  // created, 2 prepared, 6 arms' ends and 2 C starts
  EXPECT_EQ(admin_->call(log).versions().versions_size(), 1 + 2 + 6 + 2);

  // Every session of the experiment replays bit for bit, its end state the pushed version.
  const proto::SessionList all = admin_->call(list).sessions();
  for (const auto& s : all.sessions()) {
    const auto replay = flocke({"session", "replay", std::to_string(s.id())});
    EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
    EXPECT_NE(replay.out.find("all " + std::to_string(s.frame_count()) +
                              " steps match; the end state equals version " +
                              s.end_version().substr(0, 12)),
              std::string::npos)
        << replay.out;
  }
}

// flocke ab at a real pace: --duration at --rate gives each arm its steps; and what people
// type wrong is refused before anything runs.
TEST_F(RobotSession, TheAbExperimentTakesADurationAtARate) {
  const auto r = flocke({"--json", "ab", "--brain", "paced", "--prepare", "--prepare-sessions", "1",
                         "--prepare-steps", "200", "--duration", "1s", "--rate", "300"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto table = nlohmann::json::parse(r.out);
  for (const char* arm : {"A", "B", "C"}) {
    EXPECT_EQ(table[arm]["steps"], 300) << arm;
    EXPECT_GE(table[arm]["seconds"].get<double>(), 0.95) << arm;  // paced, not as fast as possible
  }
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"ab", "--brain", "paced", "--rate", "nan"},
        {"ab", "--brain", "paced", "--duration", "soon", "--rate", "50"},
        {"ab", "--brain", "paced", "--duration", "10s"},
        {"ab", "--brain", "paced", "--seeds", "0"}}) {
    const auto refused = flocke(bad);
    EXPECT_NE(refused.status, 0) << bad.back();
    EXPECT_FALSE(refused.err.empty()) << bad.back();
  }
}

}  // namespace
}  // namespace flocke::testing
