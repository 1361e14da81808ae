// Retention removes what nothing can reach, and never what a ref, the ref log, a session or
// a job can; diffs count changed values per tensor. Ages run on the test's clock.
#include <random>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class Retention : public TempStore {
 protected:
  void SetUp() override {
    TempStore::SetUp();
    reg_.emplace(store_path(), testing::options_with(clock_));
    state_ = testing::fresh_state();
    reg_->create_brain("rex", "freenove", "freenove-560", state_.topology_fingerprint());
    plastic_ = testing::plastic_synapses("freenove-560", 1);
  }
  // A chain of n versions on head, each a 1 % change of the last.
  std::vector<std::string> chain(int n, const std::string& from) {
    std::vector<std::string> ids;
    std::string head = from;
    for (int i = 0; i < n; ++i) {
      testing::perturb_plastic_weights(state_, plastic_, 0.01, rng_);
      head =
          reg_->push("rex", state_, PushOptions{head, testing::robot(), "", {}, {}, {}}).version.id;
      ids.push_back(head);
    }
    return ids;
  }
  // Two days on, under a one-day minimum age: whatever is unreachable now goes.
  RetentionReport retain_after_two_days(RetentionPolicy policy = {}) {
    clock_.advance(std::chrono::hours(48));
    policy.min_age = std::chrono::hours(24);
    return reg_->apply_retention(policy);
  }

  testing::FakeClock clock_;
  std::optional<BrainRegistry> reg_;
  proto::BrainState state_;
  std::vector<std::uint32_t> plastic_;
  std::mt19937 rng_{5};
};

TEST_F(Retention, NothingReachableFromARefIsRemoved) {
  const auto ids = chain(30, "");
  const auto report = retain_after_two_days();
  EXPECT_EQ(report.versions_removed, 0);
  EXPECT_EQ(report.chunks_removed, 0);
  for (const auto& id : ids) EXPECT_NO_THROW(reg_->checkout(id));
}

TEST_F(Retention, AnAbandonedBranchIsRemovedAndEverythingElseStillVerifies) {
  const auto main_line = chain(10, "");
  // A branch off version 5 that is then deleted by moving its ref back to main.
  std::string b = main_line[4];
  std::vector<std::string> branch;
  for (int i = 0; i < 6; ++i) {
    testing::perturb_plastic_weights(state_, plastic_, 0.05, rng_);
    branch.push_back(reg_->commit("rex", state_, {b}, testing::robot(), "experiment").id);
    b = branch.back();
  }
  reg_->move_ref("rex", "experiment", "", b, "ana", "try");
  reg_->move_ref("rex", "experiment", b, main_line[4], "ana", "abandon");
  const auto before = reg_->size();
  // Too young under the default policy (30 days): nothing goes; and while the ref log
  // names the branch's head (undo could go back to it), nothing goes either.
  EXPECT_EQ(reg_->apply_retention(RetentionPolicy{}).versions_removed, 0);
  EXPECT_EQ(retain_after_two_days().versions_removed, 0);
  // Once the ref log's window has passed the moves, the branch goes.
  RetentionPolicy policy;
  policy.ref_log_window = std::chrono::hours(1);
  const auto report = retain_after_two_days(policy);
  EXPECT_EQ(report.versions_removed, 6);
  EXPECT_GT(report.chunks_removed, 0);
  EXPECT_GT(report.bytes_freed, 0);
  EXPECT_LT(reg_->size().chunk_payload_bytes, before.chunk_payload_bytes);
  for (const auto& id : branch) EXPECT_THROW(reg_->checkout(id), Error);
  for (const auto& id : main_line)
    EXPECT_EQ(reg_->checkout(id).tensors_size(), state_.tensors_size());
  EXPECT_TRUE(reg_->verify().ok());
}

TEST_F(Retention, SessionsLiveOrEndedAndJobsKeepTheirVersions) {
  const auto main_line = chain(3, "");
  const std::string session_version =
      reg_->commit("rex", state_, {main_line[0]}, testing::robot(), "on the robot").id;
  testing::perturb_plastic_weights(state_, plastic_, 0.05, rng_);
  const std::string job_version =
      reg_->commit("rex", state_, {main_line[0]}, Author{AuthorKind::kJob, "job-1"}, "").id;
  testing::perturb_plastic_weights(state_, plastic_, 0.05, rng_);
  const std::string orphan = reg_->commit("rex", state_, {main_line[0]}, testing::robot(), "").id;
  reg_->sessions().start("rex", "dog-1", SessionKind::kHardware, session_version);
  testing::perturb_plastic_weights(state_, plastic_, 0.05, rng_);
  const std::string ended_version =
      reg_->commit("rex", state_, {main_line[0]}, testing::robot(), "").id;
  const auto ended = reg_->sessions().start("rex", "dog-2", SessionKind::kSim, main_line[0]);
  reg_->sessions().end(ended, SessionStatus::kEnded, ended_version, "{}");
  reg_->jobs().submit("rex", "{}", job_version);
  EXPECT_EQ(retain_after_two_days().versions_removed, 1);
  EXPECT_NO_THROW(reg_->checkout(ended_version));
  EXPECT_NO_THROW(reg_->checkout(session_version));
  EXPECT_NO_THROW(reg_->checkout(job_version));
  EXPECT_THROW(reg_->checkout(orphan), Error);
}

// A rollback leaves the newer version reachable only through the ref log; retention keeps
// it, so undo still works afterwards.
TEST_F(Retention, UndoWorksAfterRetention) {
  const auto ids = chain(3, "");
  reg_->rollback("rex", "head", ids[0], "ana", "walks worse");
  EXPECT_EQ(retain_after_two_days().versions_removed, 0);
  EXPECT_EQ(reg_->undo("rex", "head", "ana"), ids[2]);
  EXPECT_EQ(reg_->checkout(ids[2]).SerializeAsString(), state_.SerializeAsString());
}

// With a ref-log window, a version named only by old moves is removed, and undo says so.
TEST_F(Retention, UndoToAVersionRetentionRemovedIsAnErrorNamingIt) {
  const auto ids = chain(3, "");
  reg_->rollback("rex", "head", ids[0], "ana", "walks worse");
  RetentionPolicy policy;
  policy.ref_log_window = std::chrono::hours(1);
  EXPECT_EQ(retain_after_two_days(policy).versions_removed, 2);
  try {
    reg_->undo("rex", "head", "ana");
    FAIL() << "undid a move to a removed version";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNotFound);
    EXPECT_NE(std::string(e.what()).find(ids[2]), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("retention"), std::string::npos) << e.what();
  }
  EXPECT_EQ(reg_->ref("rex", "head"), ids[0]);
}

TEST_F(Retention, DiffCountsChangedValuesPerTensor) {
  const auto ids = chain(1, "");
  proto::BrainState next = state_;
  auto* w = testing::tensor(next, "topology.weight")->mutable_floats();
  w->Set(static_cast<int>(plastic_[0]), w->Get(static_cast<int>(plastic_[0])) + 0.25f);
  w->Set(static_cast<int>(plastic_[1]), w->Get(static_cast<int>(plastic_[1])) - 0.5f);
  const std::string to =
      reg_->push("rex", next, PushOptions{ids[0], testing::robot(), "", {}, {}, {}}).version.id;
  for (const TensorDiff& d : reg_->diff(ids[0], to)) {
    if (d.name == "topology.weight") {
      EXPECT_EQ(d.changed, 2u);
      EXPECT_NEAR(d.max_abs_delta, 0.5, 1e-6);
      EXPECT_NEAR(d.mean_abs_delta, 0.375, 1e-6);
    } else {
      EXPECT_EQ(d.changed, 0u) << d.name;
    }
  }
}

}  // namespace
}  // namespace flocke::storage
