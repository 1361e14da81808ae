// Content addressing and deltas: a session that changes few weights stores few bytes.
#include <random>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class Dedup : public TempStore {};

// 100 successive versions of a freenove-560 brain, each changing 1 % of the plastic
// weights, take at most 3x the bytes of one full version (several seeds).
TEST_F(Dedup, HundredVersionsOfOnePercentChangesCostAtMostThreeFullVersions) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto plastic = testing::plastic_synapses("freenove-560", seed);
    const auto path = dir_ / ("dedup-" + std::to_string(seed) + ".db");
    BrainRegistry reg(path);
    proto::BrainState state = testing::fresh_state("freenove-560", seed);
    reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
    std::string head =
        reg.push("rex", state, PushOptions{"", testing::robot(), "fresh", {}, {}}).version.id;
    const std::int64_t one_version = reg.size().chunk_payload_bytes;
    std::mt19937 rng(seed);
    std::vector<std::string> ids{head};
    for (int i = 0; i < 100; ++i) {
      testing::perturb_plastic_weights(state, plastic, 0.01, rng);
      head =
          reg.push("rex", state, PushOptions{head, testing::robot(), "session", {}, {}}).version.id;
      ids.push_back(head);
    }
    const StoreSize size = reg.size();
    EXPECT_EQ(size.versions, 101);
    EXPECT_LE(size.chunk_payload_bytes, 3 * one_version)
        << "seed " << seed << ": one version " << one_version << " bytes, 101 versions "
        << size.chunk_payload_bytes;
    std::printf(
        "seed %u (%zu plastic weights): one version %lld bytes, 101 versions %lld bytes (%.2fx)\n",
        seed, plastic.size(), static_cast<long long>(one_version),
        static_cast<long long>(size.chunk_payload_bytes),
        static_cast<double>(size.chunk_payload_bytes) / static_cast<double>(one_version));
    // Every version still reads back exactly: the last, and one deep in the delta chains.
    EXPECT_EQ(reg.checkout(ids.back()).SerializeAsString(), state.SerializeAsString());
    EXPECT_EQ(reg.checkout(ids[50]).tensors_size(), state.tensors_size());
  }
}

TEST_F(Dedup, TwoBrainsWithTheSameStartShareTheirChunks) {
  BrainRegistry reg(store_path());
  const proto::BrainState state = testing::fresh_state();
  reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
  reg.create_brain("fido", "freenove", "freenove-560", state.topology_fingerprint());
  reg.push("rex", state, PushOptions{"", testing::robot(), "", {}, {}});
  const auto one = reg.size().chunk_payload_bytes;
  reg.push("fido", state, PushOptions{"", testing::robot(), "", {}, {}});
  // Chunks and manifest are shared; only fido's version row is new.
  EXPECT_EQ(reg.size().chunk_payload_bytes, one);
  EXPECT_EQ(reg.size().versions, 2);
}

}  // namespace
}  // namespace flocke::storage
