// Every verb of the flocke CLI end to end against a real flocke-server, with the --json
// shape each prints, its exit status, and the one-line errors people meet.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <future>
#include <thread>

#include "client/lib/brain_file.h"
#include "client/lib/frame_file.h"
#include "client/lib/session_stream.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "server_process.h"

namespace flocke {
namespace {

using nlohmann::json;
using testing::CommandResult;
using testing::ServerProcess;

class FlockeCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("flocke-cli-test-" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    std::filesystem::create_directories(*dir_ / "data");
    server_ = new ServerProcess(*dir_ / "data");
  }
  static void TearDownTestSuite() {
    delete server_;
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }

  // flocke --server ... --token ... ARGS
  CommandResult flocke(std::vector<std::string> args, const std::string& token = "") {
    std::vector<std::string> all = {FLOCKE_CLI_BINARY, "--server", server_->address(), "--token",
                                    token.empty() ? server_->admin_token() : token};
    all.insert(all.end(), args.begin(), args.end());
    return testing::run_command(all, *dir_);
  }
  // The same with --json, expecting success and one JSON document.
  json flocke_json(std::vector<std::string> args, const std::string& token = "") {
    args.push_back("--json");
    const CommandResult r = flocke(args, token);
    EXPECT_EQ(r.status, 0) << r.err;
    try {
      return json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not JSON: " << r.out << "\n" << r.err;
      return json::object();
    }
  }
  client::SessionOptions robot_session(const std::string& brain, const std::string& token) {
    client::SessionOptions o;
    o.connect.server = server_->address();
    o.connect.token = token;
    o.brain = brain;
    o.spool_dir = *dir_ / ("spool-" + brain);
    o.frames_per_batch = 10;
    return o;
  }

  static std::filesystem::path* dir_;
  static ServerProcess* server_;
};
std::filesystem::path* FlockeCli::dir_ = nullptr;
ServerProcess* FlockeCli::server_ = nullptr;

proto::Frame frame_at(std::uint64_t sequence) {
  proto::Frame f;
  f.set_sequence(sequence);
  f.set_time_s(0.005 * static_cast<double>(sequence + 1));
  for (int j = 0; j < 12; ++j) {
    f.add_joint_angle_rad(0.01f * static_cast<float>(j));
    f.add_command(0.0f);
  }
  f.set_competence(0.5f);
  return f;
}

TEST_F(FlockeCli, BrainVerbsCreateListShowLogTagRollbackUndoReflogAndDelete) {
  const json created = flocke_json({"brain", "create", "rex", "--body", "freenove", "--seed", "3"});
  EXPECT_EQ(created["name"], "rex");
  EXPECT_EQ(created["preset"], "freenove-560");
  const std::string v1 = created["head"]["id"];
  EXPECT_EQ(v1.size(), 64u);
  EXPECT_EQ(created["refs"]["head"], v1);

  const json list = flocke_json({"brain", "list"});
  ASSERT_TRUE(list["brains"].is_array());
  bool found = false;
  for (const auto& b : list["brains"]) found |= b["name"] == "rex";
  EXPECT_TRUE(found) << list.dump();
  EXPECT_EQ(flocke_json({"brain", "show", "rex"})["head"]["id"], v1);

  // A second version through the file verbs: export, change, push on its parent.
  const auto file = *dir_ / "rex.brain";
  EXPECT_EQ(flocke_json({"brain", "export", "rex", file.string()})["id"], v1);
  proto::BrainState state = read_brain_file(file);
  state.mutable_counters()->set_total_steps(777);
  write_brain_file(file, state);
  const json pushed = flocke_json(
      {"version", "push", "rex", file.string(), "--parent", v1, "--message", "by hand"});
  const std::string v2 = pushed["version"]["id"];
  EXPECT_EQ(pushed["ref"], "head");
  EXPECT_TRUE(pushed["new_version"].get<bool>());
  EXPECT_EQ(pushed["version"]["parents"][0], v1);

  const json log = flocke_json({"brain", "log", "rex"});
  ASSERT_EQ(log["versions"].size(), 2u);
  EXPECT_EQ(log["versions"][0]["id"], v2);
  EXPECT_EQ(log["versions"][0]["total_steps"], "777");  // proto3 JSON: 64-bit ints are strings
  EXPECT_EQ(flocke_json({"version", "show", "rex", "head~1"})["id"], v1);
  const auto pulled = *dir_ / "pulled.brain";
  EXPECT_EQ(flocke_json({"version", "pull", "rex", "head", "-o", pulled.string()})["id"], v2);
  EXPECT_EQ(read_brain_file(pulled).counters().total_steps(), 777u);

  const json diff = flocke_json({"brain", "diff", "rex", v1, v2});
  EXPECT_EQ(diff["from"], v1);
  EXPECT_EQ(diff["to"], v2);
  EXPECT_FALSE(diff["synapse_groups"].empty());
  bool steps_seen = false;
  for (const auto& s : diff["scalars"]) {
    if (s["name"] == "total_steps") {
      EXPECT_EQ(s["to"].get<double>() - s["from"].get<double>(), 777.0);
      steps_seen = true;
    }
  }
  EXPECT_TRUE(steps_seen) << diff.dump();
  ASSERT_EQ(diff["readouts"].size(), 2u) << diff.dump();
  EXPECT_EQ(diff["readouts"][0]["name"], "readout (imitation)");

  EXPECT_EQ(flocke_json({"brain", "tag", "rex", "stable", v1})["version"], v1);
  EXPECT_EQ(flocke_json({"brain", "rollback", "rex", "stable", "--why", "bad session"})["version"],
            v1);
  EXPECT_EQ(flocke_json({"brain", "show", "rex"})["head"]["id"], v1);
  EXPECT_EQ(flocke_json({"brain", "undo", "rex"})["version"], v2);
  const json reflog = flocke_json({"brain", "reflog", "rex"});
  ASSERT_GE(reflog["moves"].size(), 3u);
  EXPECT_EQ(reflog["moves"][0]["new_version"], v2);  // the undo, newest first
  EXPECT_NE(reflog["moves"][1]["why"].get<std::string>().find("bad session"), std::string::npos);

  // A stale parent is a conflict naming both versions, exit 1, one line.
  const CommandResult stale = flocke({"version", "push", "rex", file.string(), "--parent", v1});
  EXPECT_EQ(stale.status, 1);
  EXPECT_NE(stale.err.find(v1), std::string::npos) << stale.err;
  EXPECT_NE(stale.err.find(v2), std::string::npos) << stale.err;
  EXPECT_EQ(std::count(stale.err.begin(), stale.err.end(), '\n'), 1) << stale.err;

  // import makes a brain from a file; delete takes it away and frees the name.
  const json imported = flocke_json({"brain", "import", "rex-copy", file.string()});
  EXPECT_EQ(imported["version"]["author_kind"], "import");
  EXPECT_EQ(flocke({"brain", "delete", "rex-copy"}).status, 2) << "delete without --yes ran";
  EXPECT_TRUE(flocke_json({"brain", "delete", "rex-copy", "--yes"}).is_object());
  const CommandResult gone = flocke({"brain", "show", "rex-copy"});
  EXPECT_EQ(gone.status, 1);
  EXPECT_EQ(gone.err, "flocke: no brain named 'rex-copy'\n");
}

TEST_F(FlockeCli, RobotAndUserVerbsAddListGrantRevokeRotateRemove) {
  flocke_json({"brain", "create", "max"});
  const json added = flocke_json({"robot", "add", "dog-7", "--brain", "max"});
  EXPECT_EQ(added["name"], "dog-7");
  const std::string token = added["token"];
  EXPECT_EQ(token.size(), 64u);
  const json robots = flocke_json({"robot", "list"});
  bool granted = false;
  for (const auto& p : robots["principals"]) {
    EXPECT_EQ(p["kind"], "robot");
    if (p["name"] == "dog-7") granted = p["grants"] == json::array({"max"});
  }
  EXPECT_TRUE(granted) << robots.dump();
  // The robot sees its brain and nothing else.
  EXPECT_EQ(flocke_json({"brain", "list"}, token)["brains"].size(), 1u);
  EXPECT_TRUE(flocke_json({"robot", "revoke", "dog-7", "max"}).is_object());
  EXPECT_TRUE(flocke_json({"brain", "list"}, token)["brains"].empty());
  EXPECT_TRUE(flocke_json({"robot", "grant", "dog-7", "max"}).is_object());
  const std::string rotated = flocke_json({"robot", "rotate", "dog-7"})["token"];
  EXPECT_NE(rotated, token);
  EXPECT_EQ(flocke({"brain", "list"}, token).status, 1) << "the old token still works";
  EXPECT_EQ(flocke_json({"brain", "list"}, rotated)["brains"].size(), 1u);
  EXPECT_TRUE(flocke_json({"robot", "remove", "dog-7"}).is_object());

  const json viewer = flocke_json({"user", "add", "ana"});
  EXPECT_FALSE(flocke_json({"user", "list"})["principals"].empty());
  const CommandResult denied = flocke({"brain", "create", "nope"}, viewer["token"]);
  EXPECT_EQ(denied.status, 1);
  EXPECT_NE(denied.err.find("may not"), std::string::npos) << denied.err;
  EXPECT_TRUE(flocke_json({"user", "rotate", "ana"})["token"].is_string());
  EXPECT_TRUE(flocke_json({"user", "remove", "ana"}).is_object());
}

TEST_F(FlockeCli, SessionVerbsUploadListShowExportWatchAndStop) {
  flocke_json({"brain", "create", "lab"});
  // upload: a flocke-train telemetry file becomes a session.
  const auto telemetry = *dir_ / "run.frames";
  {
    FrameFileWriter writer(telemetry, 25);
    for (std::uint64_t i = 0; i < 100; ++i) writer.add(frame_at(i));
    writer.close();
  }
  const json uploaded = flocke_json({"session", "upload", "lab", telemetry.string()});
  EXPECT_EQ(uploaded["status"], "ended");
  EXPECT_EQ(uploaded["frame_count"], "100");
  const std::string id = uploaded["id"];
  EXPECT_EQ(flocke_json({"session", "show", id})["frame_count"], "100");
  const json listed = flocke_json({"session", "list", "--brain", "lab"});
  ASSERT_EQ(listed["sessions"].size(), 1u);
  EXPECT_EQ(listed["sessions"][0]["id"], id);
  const CommandResult csv = flocke({"session", "export", id});
  EXPECT_EQ(csv.status, 0) << csv.err;
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 101);  // header + 100 frames

  // watch and stop a live robot session.
  const std::string robot = flocke_json({"robot", "add", "dog-9", "--brain", "lab"})["token"];
  auto stream = client::SessionStream::start(robot_session("lab", robot));
  const std::string live = std::to_string(stream->id());
  EXPECT_EQ(flocke_json({"session", "list", "--live"})["sessions"][0]["id"], live);
  auto watcher = std::async(std::launch::async, [&] {
    return flocke({"session", "watch", live, "--frames", "30", "--json"});
  });
  std::uint64_t sequence = 0;
  while (watcher.wait_for(std::chrono::milliseconds(5)) != std::future_status::ready &&
         sequence < 20000) {
    stream->add(frame_at(sequence++));
  }
  const CommandResult watched = watcher.get();
  EXPECT_EQ(watched.status, 0) << watched.err;
  EXPECT_EQ(std::count(watched.out.begin(), watched.out.end(), '\n'), 30) << watched.out;
  EXPECT_TRUE(json::parse(watched.out.substr(0, watched.out.find('\n'))).contains("sequence"));

  EXPECT_EQ(flocke_json({"session", "stop", live, "--reason", "battery"})["robot"], "dog-9");
  for (int i = 0; i < 500 && !stream->stop_requested(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(stream->stop_requested());
  Brain brain(BrainConfig{});
  const auto end =
      stream->finish(save_brain_state(brain), R"({"stopped": true})", std::chrono::seconds(20));
  EXPECT_EQ(end.frames_stored, static_cast<std::int64_t>(sequence));
  EXPECT_EQ(flocke_json({"session", "show", live})["status"], "ended");
}

TEST_F(FlockeCli, JobVerbsSubmitWatchListShowAndCancel) {
  flocke_json({"brain", "create", "gym"});
  const json job = flocke_json({"job", "submit", "gym", "--steps", "400", "--seed", "2"});
  const std::string id = job["id"];
  EXPECT_TRUE(job["status"] == "queued" || job["status"] == "running") << job.dump();
  // watch --json: one progress line per event, then the job itself.
  const CommandResult watched = flocke({"job", "watch", id, "--json"});
  EXPECT_EQ(watched.status, 0) << watched.err;
  const std::string last = watched.out.substr(watched.out.rfind('\n', watched.out.size() - 2) + 1);
  const json final_job = json::parse(last);
  EXPECT_EQ(final_job["status"], "succeeded");
  EXPECT_EQ(final_job["result_version"].get<std::string>().size(), 64u);
  EXPECT_EQ(flocke_json({"job", "show", id})["status"], "succeeded");
  EXPECT_FALSE(flocke_json({"job", "list"})["jobs"].empty());

  const std::string long_job = flocke_json({"job", "submit", "gym", "--steps", "5000000"})["id"];
  const json cancelled = flocke_json({"job", "cancel", long_job});
  EXPECT_EQ(cancelled["status"], "cancelled");
  EXPECT_EQ(flocke({"job", "watch", long_job}).status, 1) << "a cancelled job's watch exited 0";
  EXPECT_EQ(flocke({"job", "submit", "gym", "--scene", "moon"}).status, 1);
  const auto maze = flocke({"job", "submit", "gym", "--scene", "wall", "--course", "maze"});
  EXPECT_EQ(maze.status, 1);
  EXPECT_NE(maze.err.find("known: seeded, reference"), std::string::npos) << maze.err;
  // The course a job was asked for is the one it keeps and runs.
  const json reference = flocke_json(
      {"job", "submit", "gym", "--scene", "wall", "--course", "reference", "--steps", "200"});
  EXPECT_EQ(json::parse(reference["spec_json"].get<std::string>())["course"], "reference");
}

TEST_F(FlockeCli, ServerStatusAndTheOneLineErrors) {
  const json status = flocke_json({"server", "status"});
  EXPECT_NE(status["server"].get<std::string>().find("flocke-server"), std::string::npos);
  EXPECT_TRUE(status.contains("live_sessions"));

  const CommandResult bad_token = flocke({"brain", "list"}, std::string(64, 'a'));
  EXPECT_EQ(bad_token.status, 1);
  EXPECT_EQ(bad_token.err, "flocke: the token is not valid (revoked, rotated or mistyped)\n");

  const CommandResult refused = testing::run_command(
      {FLOCKE_CLI_BINARY, "--server", "127.0.0.1:1", "--token", "x", "brain", "list"}, *dir_);
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("cannot reach flocke-server at 127.0.0.1:1"), std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;

  EXPECT_EQ(flocke({"brain", "frobnicate"}).status, 2);
  EXPECT_EQ(flocke({}).status, 2);
  EXPECT_EQ(flocke({"session", "show", "not-a-number"}).status, 2);
  flocke_json({"brain", "create", "errors"});
  const CommandResult unknown_version = flocke({"version", "show", "errors", "deadbeef00"});
  EXPECT_EQ(unknown_version.status, 1);
  EXPECT_NE(unknown_version.err.find("deadbeef00"), std::string::npos) << unknown_version.err;
}

}  // namespace
}  // namespace flocke
