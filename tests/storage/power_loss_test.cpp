// Acknowledged means durable, power loss included: a robot's pushes, ref moves, frame
// batches and session ends run on a store through the power-loss VFS, the power goes at a
// random write or sync (in the middle of a push, a checkpoint, a close, ...), and the
// store is reopened with the default VFS. Every write a call acknowledged must be there
// and whole, the head where an acknowledged or the interrupted call left it, and verify
// must pass. At least 200 simulated power cuts.
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "power_loss_vfs.h"
#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::PowerLossVfs;
using testing::TempStore;

// What the store has acknowledged, across the power cuts of one store file.
struct Acknowledged {
  std::map<std::string, std::string> versions;             // id -> the pushed state, serialised
  std::string head;                                        // where head was left by the last call
  std::size_t head_moves = 0;                              // ref-log entries of head
  std::map<std::int64_t, std::set<std::uint64_t>> frames;  // session -> sequences
  std::set<std::int64_t> ended;
  std::int64_t live_session = 0;
  std::uint64_t next_sequence = 0;
  std::int64_t calls = 0;  // acknowledged writing calls
};

// The call in flight when the power went: what it may have done before it returned.
struct InFlight {
  enum Kind { kNone, kPush, kRefMove } kind = kNone;
  std::string target;  // the ref move's target
};

class PowerLoss : public TempStore {
 protected:
  static constexpr int kCrashes = 200;
  static constexpr int kCrashesPerStore = 25;  // then a fresh store, so checks stay fast

  proto::BrainState fresh_ = testing::fresh_state("freenove-232");
  std::vector<proto::FrameBatch> telemetry_ = testing::telemetry(400, 20);
  std::mt19937 rng_{20261216};
};

// One round of a robot's work on the store through the VFS, until the power goes or the
// round ends; every call that returns is recorded as acknowledged.
void robot_round(BrainRegistry& reg, Acknowledged& ack, InFlight& in_flight, std::mt19937& rng,
                 const std::vector<proto::FrameBatch>& telemetry) {
  proto::BrainState state = reg.checkout(ack.head);
  for (int op = 0; op < 12; ++op) {
    const int what = static_cast<int>(rng() % 10);
    if (what < 4) {  // push a learnt brain
      state.mutable_counters()->set_total_steps(state.counters().total_steps() + 3000);
      auto* w = testing::tensor(state, "topology.weight")->mutable_floats();
      for (int k = 0; k < 40; ++k)
        w->Set(static_cast<int>(rng() % static_cast<unsigned>(w->size())),
               0.001f * static_cast<float>(rng() % 1000));
      in_flight = {InFlight::kPush, ""};
      const auto pushed =
          reg.push("rex", state, PushOptions{ack.head, testing::robot(), "session", {}, {}, {}});
      ack.versions[pushed.version.id] = state.SerializeAsString();
      ack.head = pushed.version.id;
      ++ack.head_moves;
      ++ack.calls;
    } else if (what < 5 && !reg.version(ack.head).parents.empty()) {  // roll back one
      const std::string target = reg.resolve("rex", "head~1");
      in_flight = {InFlight::kRefMove, target};
      reg.rollback("rex", "head", target, "ana", "try the older one");
      ack.head = target;
      ++ack.head_moves;
      ++ack.calls;
      state = reg.checkout(target);
    } else if (what < 9) {  // a second of telemetry
      if (ack.live_session == 0) {
        in_flight = {};
        ack.live_session = reg.sessions().start("rex", "dog-1", SessionKind::kHardware, ack.head);
        ack.next_sequence = 0;
        ++ack.calls;
      }
      proto::FrameBatch batch = telemetry[(ack.next_sequence / 20) % telemetry.size()];
      batch.set_first_sequence(ack.next_sequence);
      for (int i = 0; i < batch.frames_size(); ++i)
        batch.mutable_frames(i)->set_sequence(ack.next_sequence + static_cast<std::uint64_t>(i));
      in_flight = {};
      reg.sessions().append(ack.live_session, batch);
      for (const auto& f : batch.frames()) ack.frames[ack.live_session].insert(f.sequence());
      ack.next_sequence += static_cast<std::uint64_t>(batch.frames_size());
      ++ack.calls;
    } else if (ack.live_session != 0) {  // the session ends
      in_flight = {};
      reg.sessions().end(ack.live_session, SessionStatus::kEnded, ack.head, R"({"falls": 0})");
      ack.ended.insert(ack.live_session);
      ack.live_session = 0;
      ++ack.calls;
    }
  }
  in_flight = {};
}

// After the power cut, on the default VFS: everything acknowledged is there and whole.
void expect_everything_acknowledged(BrainRegistry& reg, Acknowledged& ack,
                                    const InFlight& in_flight, int crash,
                                    std::int64_t& writes_checked) {
  const std::string head = reg.ref("rex", "head").value_or("");
  if (in_flight.kind == InFlight::kPush && head != ack.head) {
    // The interrupted push landed: its version is the new head, on the acknowledged one.
    EXPECT_EQ(reg.version(head).parents, std::vector<std::string>{ack.head}) << "crash " << crash;
    ack.versions[head] = reg.checkout(head).SerializeAsString();
    ack.head = head;
    ++ack.head_moves;
  } else if (in_flight.kind == InFlight::kRefMove && head != ack.head) {
    EXPECT_EQ(head, in_flight.target) << "crash " << crash;
    ack.head = head;
    ++ack.head_moves;
  } else {
    EXPECT_EQ(head, ack.head) << "crash " << crash
                              << ": head is not where the last acknowledged call left it";
  }
  EXPECT_EQ(reg.ref_log("rex", "head").size(), ack.head_moves) << "crash " << crash;
  for (const auto& [id, serialised] : ack.versions) {
    EXPECT_EQ(reg.checkout(id).SerializeAsString(), serialised)
        << "crash " << crash << ": version " << id;
    ++writes_checked;
  }
  for (const auto& [session, sequences] : ack.frames) {
    std::set<std::uint64_t> stored;
    for (const auto& f : reg.sessions().frames(session)) stored.insert(f.sequence());
    // Stored may hold one more batch (the interrupted append); never fewer.
    EXPECT_TRUE(std::includes(stored.begin(), stored.end(), sequences.begin(), sequences.end()))
        << "crash " << crash << ": session " << session << " lost frames";
    ack.frames[session] = stored;  // the interrupted batch, if stored, is now acknowledged
    writes_checked += static_cast<std::int64_t>(sequences.size() / 20);
  }
  for (std::int64_t session : ack.ended) {
    EXPECT_EQ(reg.sessions().info(session).status, SessionStatus::kEnded) << "crash " << crash;
    ++writes_checked;
  }
  if (ack.live_session != 0 &&
      reg.sessions().info(ack.live_session).status == SessionStatus::kEnded) {
    ack.ended.insert(ack.live_session);  // the interrupted end landed
    ack.live_session = 0;
  }
  if (ack.live_session != 0) {
    // The session's next batch follows what was stored.
    ack.next_sequence =
        ack.frames[ack.live_session].empty() ? 0 : *ack.frames[ack.live_session].rbegin() + 1;
  }
}

TEST_F(PowerLoss, EveryAcknowledgedWriteSurvivesAPowerCutAtARandomPoint) {
  PowerLossVfs vfs("flocke-power-loss", 7);
  RegistryOptions through_vfs;
  through_vfs.sqlite_vfs = vfs.name();
  // Cuts inside a call (an exception), inside the close (its checkpoint), after a close.
  int in_calls = 0, in_closes = 0, after_closes = 0, store = 0;
  std::int64_t writes_checked = 0, acknowledged_calls = 0;
  while (in_calls + in_closes < kCrashes) {
    const auto path = dir_ / ("store-" + std::to_string(store++) + ".db");
    Acknowledged ack;
    {
      BrainRegistry reg(path);
      reg.create_brain("rex", "freenove", "freenove-232", fresh_.topology_fingerprint());
      ack.head = reg.push("rex", fresh_, PushOptions{"", testing::robot(), "fresh", {}, {}, {}})
                     .version.id;
      ack.versions[ack.head] = fresh_.SerializeAsString();
      ack.head_moves = 1;
    }
    for (int round = 0; round < kCrashesPerStore; ++round) {
      InFlight in_flight;
      // A round is about 50-250 writes and syncs, its close's checkpoint more: the cut
      // lands anywhere in them, or after the close.
      vfs.arm(1 + static_cast<std::int64_t>(rng_() % 300));
      bool threw = false;
      try {
        BrainRegistry reg(path, through_vfs);
        robot_round(reg, ack, in_flight, rng_, telemetry_);
      } catch (const Error& e) {
        ASSERT_TRUE(vfs.crashed()) << "a failure that was not the power cut: " << e.what();
        threw = true;
      }
      if (threw) {
        ++in_calls;
      } else if (vfs.crashed()) {
        ++in_closes;
      } else {
        vfs.crash();  // the power goes after a clean close
        ++after_closes;
      }
      vfs.reset();
      const int cut = in_calls + in_closes + after_closes;
      BrainRegistry reg(path);
      expect_everything_acknowledged(reg, ack, in_flight, cut, writes_checked);
      if (round % 5 == 4) {
        const VerifyReport report = reg.verify();
        ASSERT_TRUE(report.ok()) << "cut " << cut << ": " << report.problems.front();
      }
      if (::testing::Test::HasFailure()) return;
    }
    acknowledged_calls += ack.calls;
  }
  std::printf(
      "%d power cuts: %d inside a call, %d inside a close, %d after a close; %lld acknowledged "
      "calls (pushes, rollbacks, session starts, frame batches, session ends), all present; %lld "
      "checks of acknowledged versions, batches and ends after the cuts; %lld syncs; at the cuts "
      "%lld unsynced writes torn and %lld dropped\n",
      in_calls + in_closes + after_closes, in_calls, in_closes, after_closes,
      static_cast<long long>(acknowledged_calls), static_cast<long long>(writes_checked),
      static_cast<long long>(vfs.syncs()), static_cast<long long>(vfs.torn_writes()),
      static_cast<long long>(vfs.dropped_writes()));
}

// WAL mode is what makes a commit one sync of the log; where it does not take (a file
// system without shared memory), the store is not opened in another mode silently.
TEST_F(PowerLoss, AStoreWhereWalModeDoesNotTakeIsRefused) {
  PowerLossVfs no_shm("flocke-no-shared-memory", 1, false);
  RegistryOptions options;
  options.sqlite_vfs = no_shm.name();
  try {
    BrainRegistry reg(store_path(), options);
    FAIL() << "opened a store without WAL";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("WAL"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flocke::storage
