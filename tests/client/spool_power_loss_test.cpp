// The spool against power cuts, as storage/ has its own: a robot session (a forked
// process streaming to a real flocke-server) dies at its n-th write, for every n until one
// run no longer reaches the cut; the writes since the last sync are then dropped, torn or
// zero-filled (PowerCutEnv::power_on), the robot starts again and recovers its spool.
// Every frame the robot was told was safe (SessionStats::frames_spooled, and what the
// spool's log holds up to its last sync) must be on the server exactly once, and the
// session ended.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>

#include "client/lib/registry.h"
#include "client/lib/session_spool.h"
#include "client/lib/session_stream.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "power_cut_env.h"
#include "proto/framing.h"
#include "server_process.h"

namespace flocke::client {
namespace {

using testing::PowerCutEnv;
using testing::ServerProcess;

constexpr std::uint64_t kFrames = 120;
constexpr int kFramesPerBatch = 6;

proto::Frame frame_at(std::uint64_t sequence) {
  proto::Frame f;
  f.set_sequence(sequence);
  f.set_time_s(0.02 * static_cast<double>(sequence + 1));
  for (int j = 0; j < 12; ++j) f.add_command(0.001f * static_cast<float>(sequence % 50 + j));
  f.set_competence(0.5f);
  return f;
}

// The sequences of the frames in the whole records of the first `length` bytes of a log.
std::set<std::uint64_t> frames_in(const std::filesystem::path& log, std::uint64_t length) {
  std::string bytes = Env::standard().read_file(log);
  bytes.resize(std::min<std::size_t>(bytes.size(), length));
  framing::RecordReader reader;
  reader.feed({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  std::set<std::uint64_t> out;
  for (proto::FrameBatch batch; reader.next(batch);)
    for (const auto& f : batch.frames()) out.insert(f.sequence());
  return out;
}

class SpoolPowerLoss : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::fresh_folder("spool-power");
    std::filesystem::create_directories(dir_ / "data");
    server_.emplace(dir_ / "data");
    ConnectOptions o;
    o.server = server_->address();
    o.token = server_->admin_token();
    auto admin = Registry::connect(o);
    admin.create_brain(NewBrain("rex"));
    robot_token_ = admin.add_principal("dog-1", "robot");
    admin.grant("dog-1", "rex");
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  SessionOptions options(const std::filesystem::path& spool, Env& env) {
    SessionOptions o;
    o.connect.server = server_->address();
    o.connect.token = robot_token_;
    o.connect.connect_timeout = std::chrono::milliseconds(2000);
    o.brain = "rex";
    o.kind = "hardware";
    o.spool_dir = spool;
    o.frames_per_batch = kFramesPerBatch;
    o.window = 4;
    o.env = &env;
    return o;
  }

  // The robot: a whole session on a PowerCutEnv dying at write `cut_at`. Runs in a child
  // process, which exits at the cut (status 0, "cut" in the journal) or at the end.
  [[noreturn]] void robot(std::uint64_t cut_at, const std::filesystem::path& spool,
                          const std::filesystem::path& journal) {
    PowerCutEnv env(cut_at, journal);
    try {
      auto stream = SessionStream::start(options(spool, env));
      env.note("session " + std::to_string(stream->id()));
      // What the stream tells the robot is safe, noted as it grows: a promise made.
      std::uint64_t told = 0;
      const auto note_told = [&] {
        const std::uint64_t now = stream->stats().frames_spooled;
        if (now != told) env.note("told " + std::to_string(told = now));
      };
      for (std::uint64_t i = 0; i < kFrames; ++i) {
        stream->add(frame_at(i));
        note_told();
        if (i % 20 == 19) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      for (int i = 0; i < 100 && told < kFrames - kFrames % kFramesPerBatch; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        note_told();
      }
      const auto end =
          stream->finish(save_brain_state(Brain(BrainConfig{})), "{}", std::chrono::seconds(20));
      env.note("ended " + std::to_string(end.frames_stored));
    } catch (const std::exception& e) {
      env.note(std::string("error ") + (std::strchr(e.what(), ' ') ? "-" : e.what()));
      std::_Exit(3);
    }
    env.note("done 0");
    std::_Exit(0);
  }

  std::filesystem::path dir_;
  std::optional<ServerProcess> server_;
  std::string robot_token_;
};

TEST_F(SpoolPowerLoss, EveryFrameTheRobotWasToldIsSafeIsDeliveredOnceAfterACutAtAnyWrite) {
  ConnectOptions admin_options;
  admin_options.server = server_->address();
  admin_options.token = server_->admin_token();
  int cuts = 0;
  std::uint64_t frames_checked = 0;
  std::map<int, int> recovered_by;  // 0: nothing to recover, 1: finished, 2: abandoned
  for (std::uint64_t cut_at = 1; cut_at < 1000; ++cut_at) {
    const auto spool = dir_ / ("spool-" + std::to_string(cut_at));
    const auto journal = dir_ / ("journal-" + std::to_string(cut_at));
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) robot(cut_at, spool, journal);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "the robot failed before write " << cut_at << ":\n"
        << Env::standard().read_file(journal);
    const std::string notes = Env::standard().read_file(journal);
    if (notes.find("cut ") == std::string::npos) break;  // the whole session ran: all cuts done
    ++cuts;

    // What the robot was told was safe, before the cut's losses: the frames in its log up
    // to the last sync (or all of them if the server had the end and the folder went).
    std::int64_t session = 0;
    std::uint64_t told = 0;  // frames 0 .. told-1 were promised safe by the stream's stats
    std::istringstream lines(notes);
    for (std::string kind; lines >> kind;) {
      if (kind == "session")
        lines >> session;
      else if (kind == "told")
        lines >> told;
      else
        lines.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    }
    const auto synced = PowerCutEnv::power_on(journal, cut_at);
    std::set<std::uint64_t> safe;
    const bool ended = notes.find("removed ") != std::string::npos;
    for (const auto& [log, length] : synced) {
      const auto in_log = frames_in(log, length);
      safe.insert(in_log.begin(), in_log.end());
    }
    for (std::uint64_t f = 0; f < told; ++f) safe.insert(f);
    if (session == 0) {
      EXPECT_TRUE(safe.empty()) << "cut " << cut_at << ": frames spooled without a session";
      continue;  // the cut came before the session had a spool: nothing was promised
    }

    // The robot starts again and recovers whatever its spool holds.
    int how = 0;
    for (const auto& folder : SessionStream::unfinished(spool)) {
      auto stream = SessionStream::recover(options(spool, Env::standard()), folder);
      if (stream->has_spooled_end()) {
        stream->finish_spooled(std::chrono::seconds(20));
        how = 1;
      } else {
        stream->abandon("the robot lost power", std::chrono::seconds(20));
        how = 2;
      }
    }
    ++recovered_by[how];

    auto admin = Registry::connect(admin_options);
    const proto::Session s = admin.session(session);
    EXPECT_NE(s.status(), "live") << "cut " << cut_at << ": the session was never ended";
    std::vector<std::uint64_t> stored;
    admin.every_frame(session, [&](const proto::Frame& f) { stored.push_back(f.sequence()); });
    const std::set<std::uint64_t> unique(stored.begin(), stored.end());
    EXPECT_EQ(unique.size(), stored.size()) << "cut " << cut_at << ": a frame stored twice";
    EXPECT_EQ(static_cast<std::int64_t>(stored.size()), s.frame_count());
    for (const std::uint64_t f : safe)
      EXPECT_TRUE(unique.count(f))
          << "cut " << cut_at << ": frame " << f << " was safe and is lost";
    if (ended) {
      EXPECT_EQ(stored.size(), kFrames) << "cut " << cut_at;
    }
    frames_checked += safe.size();
  }
  std::printf(
      "power cuts: %d (one at each write of a whole session), frames checked %llu, "
      "recovered: %d with nothing to do, %d finished from the spooled end, %d abandoned\n",
      cuts, static_cast<unsigned long long>(frames_checked), recovered_by[0], recovered_by[1],
      recovered_by[2]);
  EXPECT_GT(cuts, 2 * static_cast<int>(kFrames / kFramesPerBatch)) << "fewer writes than batches";
}

}  // namespace
}  // namespace flocke::client
