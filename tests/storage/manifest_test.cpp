// The manifest codec: a round trip, and damaged bytes are a kCorrupt error, never a crash.
#include "storage/internal/manifest.h"

#include <gtest/gtest.h>

#include <random>

#include "proto/error.h"

namespace flocke::storage {
namespace {

// Five tensors of 0 to 40,000 values (floats and ints), so the stream spans several chunks.
Manifest sample() {
  Manifest m;
  m.header = "header bytes";
  std::uint64_t bytes = 0;
  for (int t = 0; t < 5; ++t) {
    TensorEntry e{"tensor." + std::to_string(t),
                  t % 2 ? TensorType::kInt64 : TensorType::kFloat,
                  static_cast<std::uint64_t>(10000 * t),
                  {}};
    bytes += e.count * value_width(e.type);
    m.tensors.push_back(e);
  }
  for (std::uint64_t c = 0; c < (bytes + kChunkBytes - 1) / kChunkBytes; ++c) {
    ChunkHash h{};
    h.fill(static_cast<std::uint8_t>(c));
    m.stream_chunks.push_back(h);
  }
  return m;
}

TEST(Manifest, RoundTrips) {
  const Manifest m = sample();
  const Manifest back = decode_manifest(encode_manifest(m));
  EXPECT_EQ(back.header, m.header);
  ASSERT_EQ(back.tensors.size(), m.tensors.size());
  for (std::size_t i = 0; i < m.tensors.size(); ++i) {
    EXPECT_EQ(back.tensors[i].name, m.tensors[i].name);
    EXPECT_EQ(back.tensors[i].type, m.tensors[i].type);
    EXPECT_EQ(back.tensors[i].count, m.tensors[i].count);
  }
  EXPECT_EQ(back.stream_chunks, m.stream_chunks);
  EXPECT_EQ(back.format, 2);
}

// A chunk list that does not cover the tensors' bytes exactly is corrupt.
TEST(Manifest, AChunkListThatDoesNotFitTheTensorsIsCorrupt) {
  Manifest m = sample();
  m.stream_chunks.pop_back();
  EXPECT_THROW(decode_manifest(encode_manifest(m)), Error);
  m = sample();
  m.stream_chunks.push_back(m.stream_chunks.back());
  EXPECT_THROW(decode_manifest(encode_manifest(m)), Error);
}

// Truncations, flipped bytes and random garbage: decoded or refused as corrupt.
TEST(Manifest, DamagedBytesAreRefusedAsCorrupt) {
  const std::vector<std::uint8_t> good = encode_manifest(sample());
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    int refused = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      std::vector<std::uint8_t> bad = good;
      switch (trial % 3) {
        case 0: bad.resize(rng() % good.size()); break;
        case 1:
          for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
            bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
          break;
        case 2:
          for (auto& b : bad) b = static_cast<std::uint8_t>(rng());
          break;
      }
      try {
        decode_manifest(bad);
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::kCorrupt) << e.what();
        ++refused;
      }
    }
    EXPECT_GT(refused, 1300) << "seed " << seed;  // all truncations and garbage, most flips
  }
}

TEST(Manifest, ATensorOfTheWrongSizeIsCorrupt) {
  proto::Tensor t;
  t.set_name("snn.v");
  const std::vector<std::uint8_t> bytes(40, 0);
  EXPECT_THROW(fill_tensor(TensorType::kFloat, 11, bytes, t), Error);
  EXPECT_THROW(fill_tensor(TensorType::kInt64, UINT64_MAX / 2, bytes, t), Error);
  fill_tensor(TensorType::kFloat, 10, bytes, t);
  EXPECT_EQ(t.floats_size(), 10);
}

}  // namespace
}  // namespace flocke::storage
