// Stores written by an older flocke open, migrate and keep everything: a schema-2 store
// (written by commit 98687e3, tests/storage/data/) and the schema-1 store it derives from.
#include <sqlite3.h>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

constexpr const char* kOldHead = "b6c985bdd312520ace13d596d578823b8a71023bade24d4c7e15757ac2f41431";
constexpr const char* kOldFresh =
    "033a42dcf20eaf36cdf8e2a96d44b5d8a3535eb4328c7606aee43e9da3aa4290";

class Upgrade : public TempStore {
 protected:
  void SetUp() override {
    TempStore::SetUp();
    std::filesystem::copy_file(std::filesystem::path(FLOCKE_STORAGE_TEST_DATA) / "schema2-store.db",
                               store_path());
  }
  void sql(const char* statements) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(store_path().c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, statements, nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
};

TEST_F(Upgrade, ASchemaTwoStoreKeepsItsVersionsRefsSessionsAndFrames) {
  BrainRegistry reg(store_path());
  EXPECT_EQ(reg.ref("rex", "head"), kOldHead);
  EXPECT_EQ(reg.ref("rex", "stable"), kOldHead);
  EXPECT_EQ(reg.version(kOldHead).parents, std::vector<std::string>{kOldFresh});
  EXPECT_EQ(reg.resolve("rex", "head~1"), kOldFresh);
  EXPECT_EQ(reg.checkout(kOldHead).topology_preset(), "freenove-232");
  EXPECT_EQ(reg.checkout(kOldHead).counters().total_steps(), 500u);
  EXPECT_EQ(reg.ref_log("rex", "head").size(), 4u);
  const auto sessions = reg.sessions().of_brain("rex");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].frame_count, 50);
  EXPECT_EQ(reg.sessions().frames(sessions[0].id).size(), 50u);
  const VerifyReport report = reg.verify();
  EXPECT_TRUE(report.ok()) << report.problems.front();
  EXPECT_EQ(report.versions_checked, 2);
}

// New versions go on top of the old ones, named the new way, and everything verifies.
TEST_F(Upgrade, NewVersionsGrowOnTopOfAMigratedStore) {
  BrainRegistry reg(store_path());
  proto::BrainState state = reg.checkout(kOldHead);
  state.mutable_counters()->set_total_steps(800);
  const PushResult next = reg.push(
      "rex", state, PushOptions{kOldHead, testing::robot(), "after the upgrade", {}, {}, {}});
  EXPECT_TRUE(next.new_version);
  EXPECT_EQ(reg.resolve("rex", "head~1"), kOldHead);
  EXPECT_EQ(reg.checkout(next.version.id).SerializeAsString(), state.SerializeAsString());
  EXPECT_TRUE(reg.verify().ok());
  EXPECT_EQ(reg.apply_retention(RetentionPolicy{}).versions_removed, 0);
}

// Schema 1 is schema 2 without sessions, frames, principals and jobs.
TEST_F(Upgrade, ASchemaOneStoreIsMigratedAndKeepsItsBrains) {
  sql("DROP TABLE frame_batches; DROP TABLE sessions; DROP TABLE principals; DROP TABLE jobs; "
      "PRAGMA user_version = 1");
  BrainRegistry reg(store_path());
  EXPECT_EQ(reg.ref("rex", "head"), kOldHead);
  const auto session = reg.sessions().start("rex", "dog-1", SessionKind::kSim, kOldHead);
  EXPECT_EQ(reg.sessions().info(session).start_version, kOldHead);
  EXPECT_TRUE(reg.verify().ok());
  EXPECT_EQ(BrainRegistry::schema_version(), 5);
}

}  // namespace
}  // namespace flocke::storage
