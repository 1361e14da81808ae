// A flipped byte in a stored chunk: the version fails to load with an error naming it,
// and verify() reports it; other versions are unaffected.
#include <sqlite3.h>

#include <random>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class Corruption : public TempStore {};

// Flips one byte of the payload of the chunk with the largest whole payload.
void flip_a_byte(const std::filesystem::path& path, int byte_from_end) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* select = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT hash, payload FROM chunks WHERE base IS NULL ORDER BY "
                               "length(payload) DESC LIMIT 1",
                               -1, &select, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(select), SQLITE_ROW);
  const auto* h = static_cast<const unsigned char*>(sqlite3_column_blob(select, 0));
  std::vector<unsigned char> hash(h, h + sqlite3_column_bytes(select, 0));
  const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(select, 1));
  std::vector<unsigned char> payload(p, p + sqlite3_column_bytes(select, 1));
  sqlite3_finalize(select);
  ASSERT_GT(static_cast<int>(payload.size()), byte_from_end);
  payload[payload.size() - 1 - static_cast<std::size_t>(byte_from_end)] ^= 0x10;
  sqlite3_stmt* update = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(db, "UPDATE chunks SET payload = ? WHERE hash = ?", -1, &update, nullptr),
      SQLITE_OK);
  sqlite3_bind_blob(update, 1, payload.data(), static_cast<int>(payload.size()), SQLITE_TRANSIENT);
  sqlite3_bind_blob(update, 2, hash.data(), static_cast<int>(hash.size()), SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(update), SQLITE_DONE) << sqlite3_errmsg(db);
  EXPECT_EQ(sqlite3_changes(db), 1);
  sqlite3_finalize(update);
  sqlite3_close(db);
}

TEST_F(Corruption, AFlippedByteFailsTheVersionWithAClearErrorAndVerifyReportsIt) {
  for (int where : {3, 100, 2000}) {
    const auto path = dir_ / ("corrupt-" + std::to_string(where) + ".db");
    std::string id;
    {
      BrainRegistry reg(path);
      const proto::BrainState state = testing::fresh_state();
      reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
      id = reg.push("rex", state, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
      EXPECT_TRUE(reg.verify().ok());
    }
    flip_a_byte(path, where);
    BrainRegistry reg(path);
    try {
      reg.checkout(id);
      ADD_FAILURE() << "a corrupt version loaded (byte " << where << " from the end)";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kCorrupt);
      EXPECT_NE(std::string(e.what()).find(id), std::string::npos) << e.what();
    }
    const VerifyReport report = reg.verify();
    EXPECT_FALSE(report.ok());
    EXPECT_GE(report.problems.size(), 2u);                // the chunk, and the version that uses it
    EXPECT_EQ(report.chunks_checked, reg.size().chunks);  // every chunk was read
  }
}

TEST_F(Corruption, OtherVersionsStillLoad) {
  BrainRegistry reg(store_path());
  const proto::BrainState a = testing::fresh_state("freenove-560", 1);
  const proto::BrainState b = testing::fresh_state("freenove-232", 2);
  reg.create_brain("rex", "freenove", "freenove-560", a.topology_fingerprint());
  reg.create_brain("tiny", "freenove", "freenove-232", b.topology_fingerprint());
  const std::string big =
      reg.push("rex", a, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
  const std::string small =
      reg.push("tiny", b, PushOptions{"", testing::robot(), "", {}, {}, {}}).version.id;
  flip_a_byte(store_path(), 50);  // the largest whole chunk is the 560's
  EXPECT_THROW(reg.checkout(big), Error);
  EXPECT_EQ(reg.checkout(small).SerializeAsString(), b.SerializeAsString());
}

}  // namespace
}  // namespace flocke::storage
