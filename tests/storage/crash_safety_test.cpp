// Crash safety: a child process commits versions and frame batches and is killed with
// SIGKILL at a random moment, 200 times (a quarter of them while it is still opening). After each
// kill the reopened store is consistent: every acknowledged write is there, every version
// (acknowledged or not) is whole, and every chunk verifies.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>
#include <sstream>
#include <thread>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class CrashSafety : public TempStore {};

// The child: push versions on head and append frame batches to its own session,
// acknowledging each on the pipe only after the registry call returned.
[[noreturn]] void writer(const std::filesystem::path& path, int ack, unsigned seed,
                         const std::vector<std::uint32_t>& plastic,
                         const std::vector<proto::FrameBatch>& batches) {
  try {
    BrainRegistry reg(path);
    std::mt19937 rng(seed);
    std::string head = *reg.ref("rex", "head");
    proto::BrainState state = reg.checkout(head);
    const std::int64_t session = reg.sessions().start("rex", "dog-" + std::to_string(seed % 7),
                                                      SessionKind::kHardware, head);
    std::string line = "S " + std::to_string(session) + "\n";
    if (write(ack, line.data(), line.size()) < 0) _exit(3);
    for (std::size_t i = 0;; ++i) {
      testing::perturb_plastic_weights(state, plastic, 0.01, rng);
      head =
          reg.push("rex", state, PushOptions{head, testing::robot(), "crash test", session, {}, {}})
              .version.id;
      line = "V " + head + "\n";
      if (write(ack, line.data(), line.size()) < 0) _exit(3);
      const proto::FrameBatch& b = batches[i % batches.size()];
      proto::FrameBatch shifted = b;  // sequences continue past the prepared ones
      const std::uint64_t first = i * static_cast<std::uint64_t>(b.frames_size());
      shifted.set_first_sequence(first);
      for (int k = 0; k < shifted.frames_size(); ++k)
        shifted.mutable_frames(k)->set_sequence(first + k);
      reg.sessions().append(session, shifted);
      line = "B " + std::to_string(session) + " " + std::to_string(first) + " " +
             std::to_string(b.frames_size()) + "\n";
      if (write(ack, line.data(), line.size()) < 0) _exit(3);
    }
  } catch (...) {
    _exit(2);
  }
}

TEST_F(CrashSafety, KilledWritersLoseNothingAcknowledgedAndLeaveNoHalfVersion) {
  const proto::BrainState start = testing::fresh_state();
  const auto plastic = testing::plastic_synapses("freenove-560", 1);
  const auto batches = testing::telemetry(400, 50);
  {
    BrainRegistry reg(store_path());
    reg.create_brain("rex", "freenove", "freenove-560", start.topology_fingerprint());
    reg.push("rex", start, PushOptions{"", testing::robot(), "start", {}, {}, {}});
  }
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> delay_us(0, 10'000);
  std::int64_t acknowledged_versions = 0, acknowledged_batches = 0, checked_versions = 0;
  for (int round = 0; round < 200; ++round) {
    int pipe_fds[2];
    ASSERT_EQ(pipe(pipe_fds), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(pipe_fds[0]);
      writer(store_path(), pipe_fds[1], static_cast<unsigned>(round + 1), plastic, batches);
    }
    close(pipe_fds[1]);
    // One round in four kills the writer while it opens the store and checks out head;
    // the others once its first push is acknowledged, so the kill lands among the pushes
    // and appends however slow the machine or the build (sanitizers) is.
    std::string acks;
    if (round % 4 != 0) {
      char c = 0;
      while (acks.find("\nV ") == std::string::npos && read(pipe_fds[0], &c, 1) == 1)
        acks.push_back(c);
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng) / 4));
    }
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status))
        << "round " << round << ": the writer stopped by itself, status " << status;
    char buffer[4096];
    for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
      acks.append(buffer, static_cast<std::size_t>(n));
    close(pipe_fds[0]);

    BrainRegistry reg(store_path());
    std::istringstream lines(acks);
    std::string kind;
    while (lines >> kind) {
      if (kind == "S") {
        std::int64_t session = 0;
        lines >> session;
        ASSERT_NO_THROW(reg.sessions().info(session)) << "round " << round;
      } else if (kind == "V") {
        std::string id;
        lines >> id;
        ASSERT_NO_THROW(reg.checkout(id))
            << "round " << round << ": acknowledged version " << id << " is lost or broken";
        ++acknowledged_versions;
      } else if (kind == "B") {
        std::int64_t session = 0;
        std::uint64_t first = 0, count = 0;
        lines >> session >> first >> count;
        ASSERT_EQ(reg.sessions().frames(session, FrameRange{first, first + count - 1}).size(),
                  count)
            << "round " << round << ": acknowledged batch " << first << " of session " << session
            << " is lost";
        ++acknowledged_batches;
      }
    }
    // Head and every version written in this round (acknowledged or not) are whole.
    ASSERT_NO_THROW(reg.checkout(*reg.ref("rex", "head"))) << "round " << round;
    const auto versions = reg.versions("rex");  // newest first
    const auto written = static_cast<std::size_t>(reg.size().versions - checked_versions);
    for (std::size_t i = 0; i < written && i < versions.size(); ++i) {
      ASSERT_NO_THROW(reg.checkout(versions[i].id))
          << "round " << round << ": version " << versions[i].id << " is half written";
    }
    checked_versions = reg.size().versions;
    if (round % 20 ==
        19) {  // every chunk, and SQLite's own check (every round would take a minute)
      const VerifyReport chunks = reg.verify_chunks();
      ASSERT_TRUE(chunks.ok()) << "round " << round << ": " << chunks.problems.front();
    }
  }
  BrainRegistry reg(store_path());
  const VerifyReport report = reg.verify();
  EXPECT_TRUE(report.ok()) << report.problems.front();
  EXPECT_GE(acknowledged_versions, 150) << "the kills came too early to test anything";
  EXPECT_GT(acknowledged_batches, 50);
  std::printf(
      "200 kills: %lld acknowledged versions, %lld acknowledged batches, %lld versions, %lld "
      "chunks verified\n",
      static_cast<long long>(acknowledged_versions), static_cast<long long>(acknowledged_batches),
      static_cast<long long>(report.versions_checked),
      static_cast<long long>(report.chunks_checked));
}

}  // namespace
}  // namespace flocke::storage
