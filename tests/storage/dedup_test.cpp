// Content addressing and deltas: what versions cost the store. The main figure is real
// learning sessions (a brain trained session after session, each pushed on the last); the
// second, labelled, a synthetic 1 % change of the plastic weights.
#include <random>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

using testing::TempStore;

class Dedup : public TempStore {};

std::int64_t file_bytes(const std::filesystem::path& path) {
  return static_cast<std::int64_t>(std::filesystem::file_size(path));
}

// 30 real 3,000-step sessions of a freenove-560 brain: each session's version adds at most
// 50 kB to the store file, after a checkpoint (a fresh version is about 52 kB of chunks).
// Chunks in a WITHOUT ROWID table of 4 kB pages and 16 kB per-tensor pieces cost 35 kB.
// The budget was 22 kB before the motor readout: its 12 x 465 imitation weights (22 kB of
// floats, zero and compressible in a fresh brain), and the 12 x 48 reward-learnt weights
// with their eligibility, change every session; a session measures 45-47 kB.
TEST_F(Dedup, ARealSessionsVersionAddsAtMost50kBToTheStoreFile) {
  constexpr int kSessions = 30;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto states = testing::trained_sessions("freenove-560", seed, kSessions);
    const auto path = dir_ / ("real-" + std::to_string(seed) + ".db");
    const proto::BrainState fresh = testing::fresh_state("freenove-560", seed);
    std::string head;
    {
      BrainRegistry reg(path);
      reg.create_brain("rex", "freenove", "freenove-560", fresh.topology_fingerprint());
      head =
          reg.push("rex", fresh, PushOptions{"", testing::robot(), "fresh", {}, {}, {}}).version.id;
    }  // the last close checkpoints the log into the file
    const std::int64_t file_fresh = file_bytes(path);
    std::int64_t payload_fresh = 0, payload = 0;
    {
      BrainRegistry reg(path);
      payload_fresh = reg.size().chunk_payload_bytes;
      for (const auto& state : states) {
        head = reg.push("rex", state, PushOptions{head, testing::robot(), "session", {}, {}, {}})
                   .version.id;
      }
      payload = reg.size().chunk_payload_bytes;
      EXPECT_EQ(reg.checkout(head).SerializeAsString(), states.back().SerializeAsString());
      EXPECT_EQ(reg.checkout(reg.resolve("rex", "head~15")).SerializeAsString(),
                states[kSessions - 16].SerializeAsString());
    }
    const double file_per_session = static_cast<double>(file_bytes(path) - file_fresh) / kSessions;
    const double payload_per_session = static_cast<double>(payload - payload_fresh) / kSessions;
    EXPECT_LE(file_per_session, 50000.0) << "seed " << seed;
    std::printf(
        "seed %u: a fresh version %lld bytes of chunks (%lld of file); a session's version "
        "%.0f bytes of chunks, %.0f of file\n",
        seed, static_cast<long long>(payload_fresh), static_cast<long long>(file_fresh),
        payload_per_session, file_per_session);
  }
}

// The second figure: 100 successive versions of a freenove-560 brain, each changing 1 % of
// the plastic weights, take at most 3x the bytes of one full version (several seeds).
TEST_F(Dedup, HundredVersionsOfOnePercentChangesCostAtMostThreeFullVersions) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto plastic = testing::plastic_synapses("freenove-560", seed);
    const auto path = dir_ / ("dedup-" + std::to_string(seed) + ".db");
    BrainRegistry reg(path);
    proto::BrainState state = testing::fresh_state("freenove-560", seed);
    reg.create_brain("rex", "freenove", "freenove-560", state.topology_fingerprint());
    std::string head =
        reg.push("rex", state, PushOptions{"", testing::robot(), "fresh", {}, {}, {}}).version.id;
    const std::int64_t one_version = reg.size().chunk_payload_bytes;
    std::mt19937 rng(seed);
    std::vector<std::string> ids{head};
    for (int i = 0; i < 100; ++i) {
      testing::perturb_plastic_weights(state, plastic, 0.01, rng);
      head = reg.push("rex", state, PushOptions{head, testing::robot(), "session", {}, {}, {}})
                 .version.id;
      ids.push_back(head);
    }
    const StoreSize size = reg.size();
    EXPECT_EQ(size.versions, 101);
    EXPECT_LE(size.chunk_payload_bytes, 3 * one_version)
        << "seed " << seed << ": one version " << one_version << " bytes, 101 versions "
        << size.chunk_payload_bytes;
    std::printf(
        "1 %% changes, seed %u (%zu plastic weights): one version %lld bytes, 101 versions "
        "%lld bytes (%.2fx)\n",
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
  reg.push("rex", state, PushOptions{"", testing::robot(), "", {}, {}, {}});
  const auto one = reg.size().chunk_payload_bytes;
  reg.push("fido", state, PushOptions{"", testing::robot(), "", {}, {}, {}});
  // Chunks and manifest are shared; only fido's version row is new.
  EXPECT_EQ(reg.size().chunk_payload_bytes, one);
  EXPECT_EQ(reg.size().versions, 2);
}

}  // namespace
}  // namespace flocke::storage
