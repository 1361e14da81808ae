// The job queue: claims in order, leases that expire, only the holder reports.
#include "storage/job_queue.h"

#include <cmath>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

// The registry's jobs, on the fixture's hand-moved clock (RegistryOptions::clock).
class Jobs : public testing::StoreWithBrain {
 protected:
  void SetUp() override {
    StoreWithBrain::SetUp();
    base_ = first_;
  }
  JobQueue& q() { return reg_->jobs(); }

  std::string base_;
};

constexpr std::chrono::milliseconds kLease{30'000};

TEST_F(Jobs, JobsAreClaimedOldestFirstAndOnce) {
  const auto a = q().submit("rex", R"({"scene": "wall"})", base_);
  const auto b = q().submit("rex", R"({"scene": "flat"})", "");
  const auto first = q().claim("worker-1", kLease);
  const auto second = q().claim("worker-2", kLease);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->id, a);
  EXPECT_EQ(first->base_version, base_);
  EXPECT_EQ(second->id, b);
  EXPECT_FALSE(q().claim("worker-3", kLease));
  EXPECT_EQ(q().info(a).status, JobStatus::kRunning);
  EXPECT_EQ(q().info(a).worker, "worker-1");
}

TEST_F(Jobs, ADeadWorkersLeaseExpiresAndTheJobRunsAgain) {
  const auto id = q().submit("rex", "{}", base_);
  ASSERT_TRUE(q().claim("worker-1", kLease));
  clock_.advance(std::chrono::milliseconds(29'000));
  EXPECT_FALSE(q().claim("worker-2", kLease)) << "a live lease was taken";
  q().heartbeat(id, "worker-1", 0.4, kLease);  // renewed at 29 s: holds to 59 s
  clock_.advance(std::chrono::milliseconds(29'000));
  EXPECT_FALSE(q().claim("worker-2", kLease));
  clock_.advance(std::chrono::milliseconds(2'000));  // worker-1 died: no heartbeat for 31 s
  const auto again = q().claim("worker-2", kLease);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, id);
  EXPECT_EQ(again->attempts, 2);
  EXPECT_DOUBLE_EQ(again->progress, 0.4);
  // The old worker cannot report any more.
  EXPECT_THROW(q().heartbeat(id, "worker-1", 0.5, kLease), Error);
  EXPECT_THROW(q().succeed(id, "worker-1", base_), Error);
  q().succeed(id, "worker-2", base_);
  const JobInfo done = q().info(id);
  EXPECT_EQ(done.status, JobStatus::kSucceeded);
  EXPECT_EQ(done.result_version, base_);
  EXPECT_DOUBLE_EQ(done.progress, 1.0);
}

TEST_F(Jobs, FailureAndCancellationAreRecorded) {
  const auto a = q().submit("rex", "{}", "");
  const auto b = q().submit("rex", "{}", "");
  q().claim("worker-1", kLease);
  q().fail(a, "worker-1", "MuJoCo: model file missing");
  EXPECT_EQ(q().info(a).status, JobStatus::kFailed);
  EXPECT_EQ(q().info(a).error, "MuJoCo: model file missing");
  q().cancel(b);
  EXPECT_EQ(q().info(b).status, JobStatus::kCancelled);
  EXPECT_FALSE(q().claim("worker-1", kLease));
  EXPECT_THROW(q().cancel(b), Error);
  EXPECT_EQ(q().list().size(), 2u);
}

TEST_F(Jobs, BadInputGivesTypedErrors) {
  EXPECT_THROW(q().submit("fido", "{}", ""), Error);
  EXPECT_THROW(q().submit("rex", "steps=5", ""), Error);
  EXPECT_THROW(q().submit("rex", "{}", std::string(64, 'e')), Error);
  EXPECT_THROW(q().claim("bad worker", kLease), Error);
  EXPECT_THROW(q().info(42), Error);
  const auto id = q().submit("rex", "{}", "");
  q().claim("worker-1", kLease);
  EXPECT_THROW(q().succeed(id, "worker-1", std::string(64, 'f')), Error);
}

// A spec is parsed as JSON, not checked for braces; a progress that is not a number and a
// lease that is not positive are refused before anything is written.
TEST_F(Jobs, MalformedSpecsProgressAndLeasesAreRefused) {
  for (const char* bad : {"{garbage}", "{\"steps\": 5", "[]", "{}}"}) {
    try {
      q().submit("rex", bad, "");
      ADD_FAILURE() << "accepted the spec " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument) << e.what();
    }
  }
  EXPECT_TRUE(q().list().empty());
  const auto id = q().submit("rex", R"({"scene": "wall", "steps": 20000})", base_);
  EXPECT_THROW(q().claim("worker-1", std::chrono::milliseconds(0)), Error);
  EXPECT_THROW(q().claim("worker-1", std::chrono::milliseconds::max()), Error);
  ASSERT_TRUE(q().claim("worker-1", kLease));
  EXPECT_THROW(q().heartbeat(id, "worker-1", std::nan(""), kLease), Error);
  EXPECT_EQ(q().info(id).progress, 0.0);
  q().heartbeat(id, "worker-1", 0.5, kLease);
  EXPECT_EQ(q().info(id).progress, 0.5);
}

}  // namespace
}  // namespace flocke::storage

namespace flocke::storage {
namespace {

TEST_F(Jobs, AReleasedJobIsClaimedAgainAtOnceAndItsOldHolderLosesIt) {
  const auto id = q().submit("rex", "{}", base_);
  ASSERT_TRUE(q().claim("worker-1", kLease));
  q().heartbeat(id, "worker-1", 0.5, kLease);
  EXPECT_THROW(q().release(id, "worker-2"), Error);
  q().release(id, "worker-1");
  EXPECT_EQ(q().info(id).status, JobStatus::kQueued);
  EXPECT_EQ(q().info(id).progress, 0.0);
  const auto again = q().claim("worker-2", kLease);  // no wait for the lease
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, id);
  EXPECT_THROW(q().heartbeat(id, "worker-1", 0.6, kLease), Error);
}

}  // namespace
}  // namespace flocke::storage
