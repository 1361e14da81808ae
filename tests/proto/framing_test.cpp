// Record framing: records come back whole however the bytes are split, and a header over
// the cap is refused before its message is awaited.
#include "proto/framing.h"

#include <gtest/gtest.h>

#include <random>

#include "proto/error.h"
#include "proto/frame.pb.h"

namespace flocke::framing {
namespace {

proto::FrameBatch batch_from(std::uint64_t first, int frames) {
  proto::FrameBatch batch;
  batch.set_first_sequence(first);
  for (int i = 0; i < frames; ++i) {
    proto::Frame* f = batch.add_frames();
    f->set_sequence(first + static_cast<std::uint64_t>(i));
    f->set_dopamine(0.01f * static_cast<float>(i));
  }
  return batch;
}

std::span<const std::uint8_t> bytes_of(const std::string& s, std::size_t from, std::size_t n) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()) + from, n};
}

TEST(Framing, HeaderIsBigEndian) {
  const auto h = encode_header(0x01020304u);
  EXPECT_EQ(h[0], 1);
  EXPECT_EQ(h[3], 4);
  EXPECT_EQ(decode_header(h), 0x01020304u);
}

TEST(Framing, RecordsComeBackWholeHoweverTheStreamIsSplit) {
  std::string stream;
  for (int r = 0; r < 20; ++r) append_record(batch_from(100u * r, r), stream);
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    RecordReader reader;
    std::vector<proto::FrameBatch> out;
    for (std::size_t at = 0; at < stream.size();) {
      const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + rng() % 40);
      reader.feed(bytes_of(stream, at, n));
      at += n;
      proto::FrameBatch batch;
      while (reader.next(batch)) out.push_back(batch);
    }
    ASSERT_EQ(out.size(), 20u) << seed;
    for (int r = 0; r < 20; ++r) {
      EXPECT_EQ(out[r].SerializeAsString(), batch_from(100u * r, r).SerializeAsString());
    }
    EXPECT_FALSE(reader.partial());
  }
}

TEST(Framing, AHeaderOverTheCapIsRefusedBeforeItsMessageArrives) {
  RecordReader reader(1000);
  const auto header = encode_header(1001);
  reader.feed(header);
  proto::FrameBatch batch;
  try {
    reader.next(batch);
    FAIL() << "accepted a header over the cap";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  }
}

TEST(Framing, AMessageOverTheCapIsNotWritten) {
  std::string out = "x";
  EXPECT_THROW(append_record(batch_from(0, 1000), out, 100), Error);
  EXPECT_EQ(out, "x");
}

TEST(Framing, ARecordThatDoesNotParseIsCorrupt) {
  RecordReader reader;
  const std::string garbage = "\xff\xff\xff\xff\xff\xff";
  const auto header = encode_header(static_cast<std::uint32_t>(garbage.size()));
  reader.feed(header);
  reader.feed(bytes_of(garbage, 0, garbage.size()));
  proto::FrameBatch batch;
  try {
    reader.next(batch);
    FAIL() << "parsed garbage";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kCorrupt);
  }
}

TEST(Framing, ACutOffRecordIsPartial) {
  std::string stream;
  append_record(batch_from(0, 3), stream);
  RecordReader reader;
  reader.feed(bytes_of(stream, 0, stream.size() - 1));
  proto::FrameBatch batch;
  EXPECT_FALSE(reader.next(batch));
  EXPECT_TRUE(reader.partial());
  reader.feed(bytes_of(stream, stream.size() - 1, 1));
  EXPECT_TRUE(reader.next(batch));
  EXPECT_FALSE(reader.partial());
}

}  // namespace
}  // namespace flocke::framing
