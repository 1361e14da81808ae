// Two writers pushing on the same head: exactly one wins, the other gets a conflict, and
// no acknowledged update is lost. With threads (one connection each) and with processes.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <random>
#include <thread>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class CompareAndSwap : public TempStore {
 protected:
  void SetUp() override {
    TempStore::SetUp();
    BrainRegistry reg(store_path());
    base_state_ = testing::fresh_state();
    reg.create_brain("rex", "freenove", "freenove-560", base_state_.topology_fingerprint());
    base_ =
        reg.push("rex", base_state_, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
  }
  // A distinct state per writer and round.
  proto::BrainState variant(int writer, int round) {
    proto::BrainState s = base_state_;
    s.mutable_counters()->set_total_steps(static_cast<std::uint64_t>(1000 * round + writer + 1));
    return s;
  }

  proto::BrainState base_state_;
  std::string base_;
};

enum Outcome { kWon = 0, kLost = 1, kFailed = 2 };

Outcome push_on(const std::filesystem::path& path, const std::string& parent,
                const proto::BrainState& state, const std::string& who, std::string* id) {
  try {
    BrainRegistry reg(path);
    *id = reg.push("rex", state, PushOptions{parent, testing::robot(who), "race", {}, {}, {}})
              .version.id;
    return kWon;
  } catch (const Error& e) {
    return e.kind() == ErrorKind::kConflict ? kLost : kFailed;
  }
}

TEST_F(CompareAndSwap, TwoThreadsOnTheSameHeadExactlyOneWins) {
  std::string head = base_;
  for (int round = 0; round < 20; ++round) {
    std::atomic<int> ready{0};
    Outcome outcome[2];
    std::string id[2];
    const proto::BrainState states[2] = {variant(0, round), variant(1, round)};
    std::thread writers[2];
    for (int w = 0; w < 2; ++w) {
      writers[w] = std::thread([&, w] {
        ++ready;
        while (ready < 2) {
        }
        outcome[w] = push_on(store_path(), head, states[w], "dog-" + std::to_string(w), &id[w]);
      });
    }
    for (auto& t : writers) t.join();
    ASSERT_NE(outcome[0], kFailed);
    ASSERT_NE(outcome[1], kFailed);
    ASSERT_EQ((outcome[0] == kWon) + (outcome[1] == kWon), 1) << "round " << round;
    const std::string winner = outcome[0] == kWon ? id[0] : id[1];
    BrainRegistry reg(store_path());
    EXPECT_EQ(reg.ref("rex", "head"), winner);
    EXPECT_EQ(reg.version(winner).parents, std::vector<std::string>{head});
    head = winner;
  }
  BrainRegistry reg(store_path());
  EXPECT_EQ(reg.ref_log("rex", "head").size(), 21u);  // the first push and 20 winners
  EXPECT_EQ(reg.versions("rex").size(), 21u);         // losers stored nothing
}

TEST_F(CompareAndSwap, TwoProcessesOnTheSameHeadExactlyOneWins) {
  std::string head = base_;
  for (int round = 0; round < 10; ++round) {
    int go[2];
    ASSERT_EQ(pipe(go), 0);
    pid_t pids[2];
    for (int w = 0; w < 2; ++w) {
      const proto::BrainState state = variant(w, round);
      pids[w] = fork();
      ASSERT_GE(pids[w], 0);
      if (pids[w] == 0) {
        close(go[1]);
        char c;
        if (read(go[0], &c, 1) != 1) _exit(kFailed);
        std::string id;
        _exit(push_on(store_path(), head, state, "proc-" + std::to_string(w), &id));
      }
    }
    close(go[0]);
    const char start[2] = {'g', 'g'};
    ASSERT_EQ(write(go[1], start, 2), 2);  // both start together
    close(go[1]);
    int won = 0, lost = 0;
    for (pid_t pid : pids) {
      int status = 0;
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
      ASSERT_TRUE(WIFEXITED(status));
      won += WEXITSTATUS(status) == kWon;
      lost += WEXITSTATUS(status) == kLost;
    }
    ASSERT_EQ(won, 1) << "round " << round;
    ASSERT_EQ(lost, 1) << "round " << round;
    BrainRegistry reg(store_path());
    const std::string now = *reg.ref("rex", "head");
    EXPECT_NE(now, head);
    EXPECT_EQ(reg.version(now).parents, std::vector<std::string>{head});
    head = now;
  }
  BrainRegistry reg(store_path());
  EXPECT_EQ(reg.versions("rex").size(), 11u);
}

}  // namespace
}  // namespace flocke::storage
