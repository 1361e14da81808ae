// Threads: a registry is one thread's at a time (a second thread is refused, never let in
// to corrupt the connection), and a RegistryPool serves many threads pushing, reading and
// appending frames at once.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <set>
#include <thread>

#include "power_loss_vfs.h"
#include "storage/registry_pool.h"
#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class Threads : public TempStore {};

TEST_F(Threads, ARegistryUsedFromTwoThreadsAtOnceRefusesTheSecond) {
  // The first thread is held inside push() by its state check until the second has tried.
  std::mutex m;
  std::condition_variable cv;
  bool inside = false, tried = false;
  RegistryOptions options;
  options.check_state = [&](const proto::BrainState&) {
    std::unique_lock lock(m);
    inside = true;
    cv.notify_all();
    cv.wait(lock, [&] { return tried; });
  };
  BrainRegistry reg(store_path(), options);
  const proto::BrainState state = testing::fresh_state();
  reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
  std::string pushed;
  std::thread first([&] {
    pushed = reg.push("rex", state, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
  });
  {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return inside; });
  }
  try {
    reg.brains();
    ADD_FAILURE() << "a second thread was let into a registry in use";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("two threads"), std::string::npos) << e.what();
  }
  {
    std::lock_guard lock(m);
    tried = true;
  }
  cv.notify_all();
  first.join();
  // Taking turns is fine.
  EXPECT_EQ(reg.ref("rex", "head"), pushed);
}

// Four robots, each pushing its own brain and streaming its session's frames, and a fifth
// thread reading everyone's heads, all through one pool.
TEST_F(Threads, ManyThreadsThroughAPoolPushReadAndAppendAtOnce) {
  constexpr int kRobots = 4, kRounds = 25;
  RegistryPool pool(store_path());
  const proto::BrainState fresh = testing::fresh_state();
  const auto frames = testing::telemetry(kRounds * 20, 20);
  std::vector<std::string> first(kRobots);
  std::vector<std::int64_t> session(kRobots);
  for (int r = 0; r < kRobots; ++r) {
    auto reg = pool.acquire();
    const std::string brain = "rex-" + std::to_string(r);
    reg->create_brain(brain, "freenove", "freenove-560", fresh.topology_fingerprint());
    first[r] =
        reg->push(brain, fresh, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
    session[r] =
        reg->sessions().start(brain, "dog-" + std::to_string(r), SessionKind::kSim, first[r]);
  }
  std::atomic<int> failures{0};
  std::atomic<bool> done{false};
  std::vector<std::string> heads(first);
  std::vector<std::thread> threads;
  for (int r = 0; r < kRobots; ++r) {
    threads.emplace_back([&, r] {
      const std::string brain = "rex-" + std::to_string(r);
      proto::BrainState state = fresh;
      try {
        for (int round = 0; round < kRounds; ++round) {
          state.mutable_counters()->set_total_steps(1000u * static_cast<unsigned>(round + 1));
          state.mutable_counters()->set_session_count(static_cast<unsigned>(r));
          const std::string head =
              pool.acquire()
                  ->push(brain, state, PushOptions{heads[r], testing::robot(), "", {}, {}, {}})
                  .version.id;
          heads[r] = head;
          if (pool.acquire()->checkout(head).SerializeAsString() != state.SerializeAsString())
            ++failures;
          pool.acquire()->sessions().append(session[r], frames[static_cast<std::size_t>(round)]);
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << brain << ": " << e.what();
        ++failures;
      }
    });
  }
  std::thread reader([&] {
    try {
      while (!done) {
        for (int r = 0; r < kRobots; ++r) {
          auto reg = pool.acquire();
          const std::string brain = "rex-" + std::to_string(r);
          if (reg->checkout(reg->resolve(brain, "head")).tensors_size() != fresh.tensors_size())
            ++failures;
        }
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "reader: " << e.what();
      ++failures;
    }
  });
  for (auto& t : threads) t.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures, 0);
  auto reg = pool.acquire();
  for (int r = 0; r < kRobots; ++r) {
    const std::string brain = "rex-" + std::to_string(r);
    EXPECT_EQ(reg->ref(brain, "head"), heads[r]);
    EXPECT_EQ(reg->versions(brain).size(), static_cast<std::size_t>(kRounds + 1));
    EXPECT_EQ(reg->sessions().info(session[r]).frame_count, kRounds * 20);
  }
  EXPECT_GE(pool.open_registries(), 2u) << "the threads never overlapped";
  EXPECT_TRUE(reg->verify().ok());
}

// Appends telemetry enough for several checkpoints (the log passes 1000 pages of 1 kB a
// few times) through `append`, and says which threads wrote the store file meanwhile.
std::set<std::thread::id> store_file_writers(testing::PowerLossVfs& vfs,
                                             const std::filesystem::path& store,
                                             const std::function<void(const proto::FrameBatch&)>& append) {
  std::mutex m;
  std::set<std::thread::id> writers;
  vfs.on_write([&](const std::string& path) {
    if (path != store.string()) return;  // the log, not the store file
    std::lock_guard lock(m);
    writers.insert(std::this_thread::get_id());
  });
  for (const auto& batch : testing::telemetry(12000, 20)) append(batch);
  vfs.on_write(nullptr);
  return writers;
}

// A commit through a pool never copies the log into the store file (SQLite's checkpoint at
// 1000 pages, which the commit and its acknowledgement wait for); the pool's own thread
// does, so the log does not grow without end. The control arm is a registry of its own,
// whose commits checkpoint.
TEST_F(Threads, APoolsCommitsLeaveTheCheckpointsToThePoolsThread) {
  testing::PowerLossVfs vfs("flocke-write-watch", 1);
  RegistryOptions options;
  options.sqlite_vfs = vfs.name();
  const proto::BrainState fresh = testing::fresh_state();
  {
    RegistryPool pool(store_path(), options);
    std::int64_t session = 0;
    {
      auto reg = pool.acquire();
      reg->create_brain("rex", "freenove", "freenove-560", fresh.topology_fingerprint());
      session = reg->sessions().start("rex", "dog-1", SessionKind::kSim, "");
    }
    const auto writers = store_file_writers(vfs, store_path(), [&](const proto::FrameBatch& b) {
      pool.acquire()->sessions().append(session, b);
    });
    EXPECT_FALSE(writers.count(std::this_thread::get_id())) << "a commit checkpointed";
    EXPECT_FALSE(writers.empty()) << "nobody checkpointed";
    EXPECT_GE(pool.checkpoints(), 1);
    EXPECT_EQ(pool.checkpoint_failures(), 0);
  }
  BrainRegistry alone(store_path(), options);
  const std::int64_t session = alone.sessions().start("rex", "dog-2", SessionKind::kSim, "");
  const auto writers = store_file_writers(
      vfs, store_path(), [&](const proto::FrameBatch& b) { alone.sessions().append(session, b); });
  EXPECT_TRUE(writers.count(std::this_thread::get_id())) << "the control arm never checkpointed";
  EXPECT_TRUE(alone.verify().ok());
}

}  // namespace
}  // namespace flocke::storage
