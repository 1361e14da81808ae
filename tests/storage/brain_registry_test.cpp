// Brains, versions, refs, rollback and typed errors of the registry, on a real SQLite file.
#include "storage/brain_registry.h"

#include <sqlite3.h>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::fresh_state;
using testing::robot;
using testing::TempStore;

class Registry : public TempStore {
 protected:
  void SetUp() override {
    TempStore::SetUp();
    registry_.emplace(store_path());
    state_ = fresh_state();
    registry_->create_brain("rex", "freenove", "freenove-560", state_.topology_fingerprint());
  }
  BrainRegistry& reg() { return *registry_; }
  std::string push(const proto::BrainState& s, const std::string& parent) {
    return reg().push("rex", s, PushOptions{parent, robot(), "session", {}, {}, {}}).version.id;
  }
  proto::BrainState changed(int k) {
    proto::BrainState s = state_;
    s.mutable_counters()->set_total_steps(1000u * static_cast<unsigned>(k + 1));
    return s;
  }

  std::optional<BrainRegistry> registry_;
  proto::BrainState state_;
};

void expect_kind(ErrorKind kind, const std::function<void()>& f) {
  try {
    f();
    ADD_FAILURE() << "expected a " << error_kind_name(kind) << " error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
  }
}

TEST_F(Registry, CheckoutReturnsExactlyWhatWasPushed) {
  const std::string id = push(state_, "");
  EXPECT_EQ(id.size(), 64u);
  const proto::BrainState back = reg().checkout(id);
  EXPECT_EQ(back.SerializeAsString(), state_.SerializeAsString());
  EXPECT_EQ(reg().ref("rex", "head"), id);
}

// A version is like a git commit: pushing an older version's content on top of the head
// is a new version on top, never the old one again (the head moving back, the newer
// version unreachable).
TEST_F(Registry, HistoryNeverRewinds) {
  const std::string v1 = push(state_, "");
  const std::string v2 = push(changed(1), v1);
  const std::string v3 = push(state_, v2);  // v1's content again
  EXPECT_NE(v3, v1);
  EXPECT_EQ(reg().ref("rex", "head"), v3);
  EXPECT_EQ(reg().version(v3).parents, std::vector<std::string>{v2});
  EXPECT_EQ(reg().resolve("rex", "head~1"), v2);
  EXPECT_EQ(reg().resolve("rex", "head~2"), v1);
  EXPECT_EQ(reg().versions("rex").size(), 3u);
  EXPECT_EQ(reg().version(v3).content_hash, reg().version(v1).content_hash);
  EXPECT_EQ(reg().checkout(v3).SerializeAsString(), state_.SerializeAsString());
}

// A robot that lost the acknowledgement pushes again: the same version, nothing new stored,
// head where the first attempt put it, one ref move in the log.
TEST_F(Registry, ARetriedPushIsTheSameVersionAndStoresNothing) {
  const std::string v1 = push(state_, "");
  const std::int64_t s = reg().sessions().start("rex", "dog-1", SessionKind::kHardware, v1);
  const PushResult first =
      reg().push("rex", changed(1), PushOptions{v1, robot(), "session", s, {}, {}});
  const StoreSize size = reg().size();
  const PushResult retry =
      reg().push("rex", changed(1), PushOptions{v1, robot(), "session", s, {}, {}});
  EXPECT_EQ(retry.version.id, first.version.id);
  EXPECT_FALSE(retry.new_version);
  EXPECT_EQ(retry.ref, "head");
  EXPECT_EQ(reg().size().chunks, size.chunks);
  EXPECT_EQ(reg().size().versions, size.versions);
  EXPECT_EQ(reg().ref_log("rex", "head").size(), 2u);
  // Even after another push moved head on: still the same version, no conflict.
  const std::string v3 = push(changed(2), first.version.id);
  EXPECT_EQ(
      reg().push("rex", changed(1), PushOptions{v1, robot(), "session", s, {}, {}}).version.id,
      first.version.id);
  EXPECT_EQ(reg().ref("rex", "head"), v3);
}

// Undo took the push back; pushing it again puts it on head again (it is not mistaken for a
// retry that has already landed).
TEST_F(Registry, APushAgainAfterItsUndoMovesHeadAgain) {
  const std::string v1 = push(state_, "");
  const std::string v2 = push(changed(1), v1);
  reg().undo("rex", "head", "ana");
  ASSERT_EQ(reg().ref("rex", "head"), v1);
  const PushResult again =
      reg().push("rex", changed(1), PushOptions{v1, robot(), "session", {}, {}, {}});
  EXPECT_EQ(again.version.id, v2);
  EXPECT_FALSE(again.new_version);
  EXPECT_EQ(again.ref, "head");
  EXPECT_EQ(reg().ref("rex", "head"), v2);
}

TEST_F(Registry, APushOfTheParentsOwnContentReturnsTheParent) {
  const std::string v1 = push(state_, "");
  const PushResult again =
      reg().push("rex", state_, PushOptions{v1, robot("dog-2"), "nothing learnt", {}, {}, {}});
  EXPECT_EQ(again.version.id, v1);
  EXPECT_FALSE(again.new_version);
  EXPECT_EQ(again.ref, "");
  EXPECT_EQ(reg().versions("rex").size(), 1u);
  EXPECT_EQ(reg().ref_log("rex", "head").size(), 1u);
}

// Author, session and message are part of the version: the same content from another
// robot or session is another version (on another parent, or as a first version).
TEST_F(Registry, TheIdNamesAuthorSessionAndMessageButNoClock) {
  const VersionInfo a = reg().commit("rex", state_, {}, robot(), "first");
  const VersionInfo b = reg().commit("rex", state_, {}, robot("other"), "first");
  const VersionInfo c = reg().commit("rex", state_, {}, robot(), "another message");
  EXPECT_NE(a.id, b.id);
  EXPECT_NE(a.id, c.id);
  EXPECT_EQ(a.content_hash, b.content_hash);
  // The same commit in another store, at another time, has the same id.
  RegistryOptions at_42;
  at_42.clock = [] { return std::int64_t{42}; };
  BrainRegistry elsewhere(dir_ / "elsewhere.db", at_42);
  elsewhere.create_brain("rex", "freenove", "freenove-560", state_.topology_fingerprint());
  EXPECT_EQ(elsewhere.commit("rex", state_, {}, robot(), "first").id, a.id);
  // Another brain's identical first version is its own.
  reg().create_brain("fido", "freenove", "freenove-560", state_.topology_fingerprint());
  EXPECT_NE(reg().commit("fido", state_, {}, robot(), "first").id, a.id);
}

TEST_F(Registry, VersionRecordsParentsAuthorAndCounters) {
  const std::string first = push(state_, "");
  const std::int64_t session = reg().sessions().start("rex", "job-7", SessionKind::kSim, first);
  proto::BrainState next = changed(1);
  next.mutable_counters()->set_session_count(4);
  const std::string second =
      reg()
          .push("rex", next,
                PushOptions{first, Author{AuthorKind::kJob, "job-7"}, "trained", session, {}, {}})
          .version.id;
  const VersionInfo v = reg().version(second);
  EXPECT_EQ(v.parents, std::vector<std::string>{first});
  EXPECT_EQ(v.author.kind, AuthorKind::kJob);
  EXPECT_EQ(v.author.name, "job-7");
  EXPECT_EQ(v.session, session);
  EXPECT_EQ(v.total_steps, 2000u);
  EXPECT_EQ(v.session_count, 4u);
}

TEST_F(Registry, PushOnAStaleHeadIsAConflictNamingBothVersions) {
  const std::string base = push(state_, "");
  const std::string winner = push(changed(1), base);
  try {
    push(changed(2), base);
    ADD_FAILURE() << "a stale push was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConflict);
    EXPECT_NE(std::string(e.what()).find(winner), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(base), std::string::npos) << e.what();
  }
  EXPECT_EQ(reg().ref("rex", "head"), winner);
  EXPECT_EQ(reg().versions("rex").size(), 2u) << "the refused push left a version behind";
}

TEST_F(Registry, ALosingPushCanBeKeptAsABranch) {
  const std::string base = push(state_, "");
  const std::string winner = push(changed(1), base);
  const PushResult kept = reg().push(
      "rex", changed(2), PushOptions{base, robot(), "offline run", {}, "dog-1-offline", {}});
  EXPECT_EQ(kept.ref, "dog-1-offline");
  EXPECT_EQ(reg().ref("rex", "head"), winner);
  EXPECT_EQ(reg().ref("rex", "dog-1-offline"), kept.version.id);
}

// A push to a named branch moves that branch, never head, whatever head is; a retry finds
// it there; branch names may be paths of names (a robot's rex-01/42).
TEST_F(Registry, APushToANamedBranchNeverMovesHead) {
  const std::string base = push(state_, "");
  PushOptions options{"", robot(), "fresh arm", {}, {}, {}};
  options.branch = "ab/1797419139/a1";
  const PushResult first = reg().push("rex", changed(1), options);
  EXPECT_EQ(first.ref, "ab/1797419139/a1");
  EXPECT_EQ(reg().ref("rex", "head"), base);
  EXPECT_EQ(reg().ref("rex", "ab/1797419139/a1"), first.version.id);
  const PushResult retry = reg().push("rex", changed(1), options);
  EXPECT_EQ(retry.version.id, first.version.id);
  EXPECT_FALSE(retry.new_version);
  EXPECT_EQ(reg().ref_log("rex", "ab/1797419139/a1").size(), 1u);
  options.parent = first.version.id;
  const PushResult next = reg().push("rex", changed(2), options);
  EXPECT_EQ(reg().ref("rex", "ab/1797419139/a1"), next.version.id);
  EXPECT_EQ(reg().ref("rex", "head"), base);
  // Another writer's push on the branch is never overwritten: a conflict, or kept aside.
  options.parent = first.version.id;
  EXPECT_THROW(reg().push("rex", changed(3), options), Error);
  options.branch_on_conflict = "ab/1797419139/a1-2";
  EXPECT_EQ(reg().push("rex", changed(3), options).ref, "ab/1797419139/a1-2");
  EXPECT_EQ(reg().ref("rex", "ab/1797419139/a1"), next.version.id);
  options.branch = "head";
  EXPECT_THROW(reg().push("rex", changed(4), options), Error);
}

TEST_F(Registry, RefNamesArePathsOfValidNames) {
  for (const char* good : {"head", "rex-01/42", "ab/1797419139/c3", "a/b/c/d"})
    EXPECT_TRUE(is_valid_ref_name(good)) << good;
  for (const char* bad : {"", "/a", "a/", "a//b", "a/B", "a/.x", "a/-x", "a b/c"})
    EXPECT_FALSE(is_valid_ref_name(bad)) << bad;
  EXPECT_FALSE(is_valid_ref_name(std::string(129, 'a')));
  EXPECT_FALSE(is_valid_name("rex-01/42"));  // brains and robots stay single names
  const std::string base = push(state_, "");
  reg().move_ref("rex", "rex-01/42", "", base, "ana", "a robot's branch");
  EXPECT_EQ(reg().resolve("rex", "rex-01/42"), base);
  EXPECT_THROW(reg().move_ref("rex", "rex-01//42", "", base, "ana", ""), Error);
}

TEST_F(Registry, RollbackMovesTheRefBackAndUndoRestoresIt) {
  const std::string v1 = push(state_, "");
  const std::string v2 = push(changed(1), v1);
  const std::string v3 = push(changed(2), v2);
  EXPECT_EQ(reg().rollback("rex", "head", "head~2", "ana", "walks worse"), v1);
  EXPECT_EQ(reg().ref("rex", "head"), v1);
  EXPECT_EQ(reg().undo("rex", "head", "ana"), v3);
  EXPECT_EQ(reg().ref("rex", "head"), v3);
  // To an id prefix and to a tag.
  reg().move_ref("rex", "stable", "", v2, "ana", "best so far");
  EXPECT_EQ(reg().rollback("rex", "head", "stable", "ana", ""), v2);
  EXPECT_EQ(reg().rollback("rex", "head", v1.substr(0, 10), "ana", ""), v1);
  // Nothing was copied: still three versions.
  EXPECT_EQ(reg().versions("rex").size(), 3u);
}

TEST_F(Registry, TheRefLogSaysWhoMovedWhatWhenAndWhy) {
  const std::string v1 = push(state_, "");
  const std::string v2 = push(changed(1), v1);
  reg().rollback("rex", "head", v1, "ana", "regression on the wall task");
  const auto log = reg().ref_log("rex", "head");
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].old_version, v2);
  EXPECT_EQ(log[0].new_version, v1);
  EXPECT_EQ(log[0].who, "ana");
  EXPECT_NE(log[0].why.find("regression on the wall task"), std::string::npos);
  EXPECT_GT(log[0].at_unix_ms, 0);
  EXPECT_EQ(log[2].old_version, "");  // the first push created head
  expect_kind(ErrorKind::kNotFound, [&] { reg().ref_log("rex", "stable"); });
}

TEST_F(Registry, MoveRefIsACompareAndSwap) {
  const std::string v1 = push(state_, "");
  const std::string v2 = push(changed(1), v1);
  expect_kind(ErrorKind::kConflict, [&] { reg().move_ref("rex", "head", v1, v1, "ana", ""); });
  expect_kind(ErrorKind::kConflict, [&] { reg().move_ref("rex", "head", "", v1, "ana", ""); });
  reg().move_ref("rex", "head", v2, v1, "ana", "");
  EXPECT_EQ(reg().ref("rex", "head"), v1);
}

TEST_F(Registry, BadInputGivesTypedErrors) {
  const std::string v1 = push(state_, "");
  expect_kind(ErrorKind::kInvalidArgument,
              [&] { reg().create_brain("Rex!", "freenove", "freenove-560", 1); });
  expect_kind(ErrorKind::kInvalidArgument,
              [&] { reg().create_brain(std::string(65, 'a'), "freenove", "freenove-560", 1); });
  expect_kind(ErrorKind::kInvalidArgument,
              [&] { reg().create_brain("", "freenove", "freenove-560", 1); });
  expect_kind(ErrorKind::kConflict,
              [&] { reg().create_brain("rex", "freenove", "freenove-560", 1); });
  expect_kind(ErrorKind::kNotFound, [&] { reg().brain("fido"); });
  expect_kind(ErrorKind::kNotFound, [&] { reg().checkout(std::string(64, 'a')); });
  expect_kind(ErrorKind::kInvalidArgument, [&] { reg().checkout("head"); });
  expect_kind(ErrorKind::kNotFound, [&] { reg().resolve("rex", "nightly"); });
  expect_kind(ErrorKind::kNotFound, [&] { reg().resolve("rex", "head~5"); });
  expect_kind(ErrorKind::kInvalidArgument, [&] { reg().resolve("rex", "head~x"); });
  expect_kind(ErrorKind::kNotFound,
              [&] { reg().move_ref("rex", "stable", "", std::string(64, 'b'), "ana", ""); });
  expect_kind(ErrorKind::kInvalidArgument,
              [&] { reg().move_ref("rex", "no spaces", "", v1, "ana", ""); });
  // A state of another topology, and an empty one.
  const proto::BrainState small = fresh_state("freenove-232");
  expect_kind(ErrorKind::kInvalidArgument, [&] { push(small, v1); });
  proto::BrainState empty = state_;
  empty.clear_tensors();
  expect_kind(ErrorKind::kInvalidArgument, [&] { push(empty, v1); });
  EXPECT_EQ(reg().ref("rex", "head"), v1) << "a refused push moved head";
}

TEST_F(Registry, OversizedContentIsRefused) {
  registry_.reset();
  RegistryOptions options;
  options.limits.max_state_bytes = 1u << 20;
  registry_.emplace(store_path(), options);
  proto::BrainState big = state_;
  auto* t = big.add_tensors();
  t->set_name("huge");
  t->mutable_floats()->Resize((1 << 20) / sizeof(float) + 1, 0.5f);
  expect_kind(ErrorKind::kTooLarge, [&] { push(big, ""); });
  EXPECT_EQ(reg().versions("rex").size(), 0u);
  push(state_, "");  // under the limit
}

TEST_F(Registry, AStoreFromANewerFlockeIsRefusedWithAClearError) {
  registry_.reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store_path().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  try {
    BrainRegistry newer(store_path());
    ADD_FAILURE() << "opened a schema-99 store";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kSchema);
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("upgrade"), std::string::npos) << e.what();
  }
}

TEST_F(Registry, AnotherConnectionsWritesAreSeenAtOnceAndTheWalStaysSmall) {
  const std::string v1 = push(state_, "");
  BrainRegistry other(store_path());
  std::string head = v1;
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(reg().checkout(head).counters().total_steps(),
              i == 0 ? 0u : 1000u * static_cast<unsigned>(i));
    head = other.push("rex", changed(i), PushOptions{head, robot(), "", {}, {}, {}}).version.id;
    ASSERT_EQ(reg().ref("rex", "head"), head) << "push " << i;
  }
  // No reader holds a snapshot open, so checkpoints keep the write-ahead log bounded.
  EXPECT_LT(std::filesystem::file_size(store_path().string() + "-wal"), 8u << 20);
}

TEST_F(Registry, ReopeningTheStoreKeepsEverything) {
  const std::string v1 = push(state_, "");
  registry_.reset();
  registry_.emplace(store_path());
  EXPECT_EQ(reg().ref("rex", "head"), v1);
  EXPECT_EQ(reg().checkout(v1).SerializeAsString(), state_.SerializeAsString());
  EXPECT_EQ(reg().brain("rex").topology_preset, "freenove-560");
}

}  // namespace
}  // namespace flocke::storage

namespace flocke::storage {
namespace {

TEST_F(Registry, ADeletedBrainIsGoneByNameItsNameIsFreeAndItsVersionsStay) {
  const std::string v1 = push(state_, "");
  reg().accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  reg().accounts().grant("dog-1", "rex");
  reg().delete_brain("rex");
  expect_kind(ErrorKind::kNotFound, [&] { reg().brain("rex"); });
  expect_kind(ErrorKind::kNotFound, [&] { reg().delete_brain("rex"); });
  EXPECT_TRUE(reg().brains().empty());
  EXPECT_TRUE(reg().accounts().grants("dog-1").empty());
  EXPECT_EQ(reg().checkout(v1).SerializeAsString(), state_.SerializeAsString());
  reg().create_brain("rex", "freenove", "freenove-560", state_.topology_fingerprint());
  EXPECT_FALSE(reg().ref("rex", "head")) << "the new rex inherited the deleted one's head";
  EXPECT_FALSE(reg().accounts().is_granted("dog-1", "rex"));
}

TEST_F(Registry, ABrainWithALiveSessionOrAQueuedJobIsNotDeleted) {
  const std::string v1 = push(state_, "");
  const auto session = reg().sessions().start("rex", "dog-1", SessionKind::kSim, v1);
  expect_kind(ErrorKind::kConflict, [&] { reg().delete_brain("rex"); });
  reg().sessions().end(session, SessionStatus::kEnded, "", "{}");
  const auto job = reg().jobs().submit("rex", "{}", "");
  expect_kind(ErrorKind::kConflict, [&] { reg().delete_brain("rex"); });
  reg().jobs().cancel(job);
  reg().delete_brain("rex");
}

}  // namespace
}  // namespace flocke::storage
