// Robots and users: tokens work, are stored only as hashes, rotate and are revoked.
#include "storage/accounts.h"

#include <sqlite3.h>

#include <fstream>
#include <iterator>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class AccountsTest : public TempStore {};

TEST_F(AccountsTest, ATokenAuthenticatesItsHolderWithTheirRole) {
  BrainRegistry reg(store_path());
  const std::string dog = reg.accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  const std::string ana = reg.accounts().add("ana", PrincipalKind::kUser, Role::kAdmin);
  EXPECT_EQ(dog.size(), 64u);
  EXPECT_NE(dog, ana);
  const auto who = reg.accounts().authenticate(dog);
  ASSERT_TRUE(who);
  EXPECT_EQ(who->name, "dog-1");
  EXPECT_EQ(who->kind, PrincipalKind::kRobot);
  EXPECT_EQ(who->role, Role::kRobot);
  EXPECT_EQ(reg.accounts().authenticate(ana)->role, Role::kAdmin);
  EXPECT_FALSE(reg.accounts().authenticate(std::string(64, '0')));
  EXPECT_FALSE(reg.accounts().authenticate(""));
  EXPECT_EQ(reg.accounts().list().size(), 2u);
}

TEST_F(AccountsTest, TheStoreHoldsNoTokenOnlyItsHash) {
  std::string token;
  {
    BrainRegistry reg(store_path());
    token = reg.accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  }
  // Search every table's every text and blob for the token and its bytes.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store_path().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT count(*) FROM principals WHERE instr(CAST(token_hash AS "
                               "TEXT), ?) > 0 OR instr(name, ?) > 0",
                               -1, &q, nullptr),
            SQLITE_OK);
  sqlite3_bind_text(q, 1, token.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 2, token.c_str(), -1, SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 0);
  sqlite3_finalize(q);
  sqlite3_close(db);
  const std::string file((std::istreambuf_iterator<char>(
                             *std::make_unique<std::ifstream>(store_path(), std::ios::binary))),
                         std::istreambuf_iterator<char>());
  EXPECT_EQ(file.find(token), std::string::npos);
}

TEST_F(AccountsTest, RotatingATokenRevokesTheOldOne) {
  BrainRegistry reg(store_path());
  const std::string old_token = reg.accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  const std::string new_token = reg.accounts().rotate_token("dog-1");
  EXPECT_FALSE(reg.accounts().authenticate(old_token));
  EXPECT_EQ(reg.accounts().authenticate(new_token)->name, "dog-1");
  reg.accounts().remove("dog-1");
  EXPECT_FALSE(reg.accounts().authenticate(new_token));
}

TEST_F(AccountsTest, BadInputGivesTypedErrors) {
  BrainRegistry reg(store_path());
  reg.accounts().add("ana", PrincipalKind::kUser, Role::kViewer);
  EXPECT_THROW(reg.accounts().add("ana", PrincipalKind::kUser, Role::kViewer), Error);
  EXPECT_THROW(reg.accounts().add("Ana Lopez", PrincipalKind::kUser, Role::kViewer), Error);
  EXPECT_THROW(reg.accounts().rotate_token("bob"), Error);
  EXPECT_THROW(reg.accounts().remove("bob"), Error);
  EXPECT_THROW(role_from_name("root"), Error);
}

}  // namespace
}  // namespace flocke::storage

namespace flocke::storage {
namespace {

TEST_F(AccountsTest, ARobotIsGrantedBrainsOneByOneAndLosesThemWhenRevokedOrRemoved) {
  BrainRegistry reg(store_path());
  const auto state = testing::fresh_state();
  reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
  reg.create_brain("max", "freenove", "freenove-560", state.topology_fingerprint());
  reg.accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  EXPECT_FALSE(reg.accounts().is_granted("dog-1", "rex"));
  reg.accounts().grant("dog-1", "rex");
  reg.accounts().grant("dog-1", "rex");  // twice: a no-op
  EXPECT_TRUE(reg.accounts().is_granted("dog-1", "rex"));
  EXPECT_FALSE(reg.accounts().is_granted("dog-1", "max"));
  EXPECT_EQ(reg.accounts().grants("dog-1"), std::vector<std::string>{"rex"});
  reg.accounts().revoke("dog-1", "rex");
  EXPECT_FALSE(reg.accounts().is_granted("dog-1", "rex"));
  EXPECT_THROW(reg.accounts().revoke("dog-1", "rex"), Error);
  EXPECT_THROW(reg.accounts().grant("nobody", "rex"), Error);
  EXPECT_THROW(reg.accounts().grant("dog-1", "nothing"), Error);
  reg.accounts().grant("dog-1", "max");
  reg.accounts().remove("dog-1");
  reg.accounts().add("dog-1", PrincipalKind::kRobot, Role::kRobot);
  EXPECT_TRUE(reg.accounts().grants("dog-1").empty())
      << "a new robot of an old name inherited grants";
}

}  // namespace
}  // namespace flocke::storage
