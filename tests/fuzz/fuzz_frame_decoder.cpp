// libFuzzer target for the record framing (proto/framing.h): a peer or a telemetry file
// controls every byte RecordReader sees and how the bytes arrive, so the input chooses
// both. Input: byte 0 gives k (0-15), the next k bytes are the sizes of the pieces fed in
// turn (0 = an empty feed; k = 0: the stream in one piece), the rest is the stream. The
// only errors allowed are flocke::Error kTooLarge and kCorrupt; a stream must decode the
// same whole as in pieces; every Envelope read must serialise and read back to itself.
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/stubs/logging.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "proto/api.pb.h"
#include "proto/error.h"
#include "proto/framing.h"

namespace {

using Bytes = std::span<const std::uint8_t>;

constexpr std::uint32_t kMaxRecordBytes = 1u << 20;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_frame_decoder: %s\n", what.c_str());
  std::abort();
}

Bytes bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// Map entries sorted, so equal messages give equal bytes (NaN floats included).
std::string canonical(const google::protobuf::MessageLite& message) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    if (!message.SerializeToCodedStream(&coded)) fail("a parsed envelope does not serialise");
  }
  return out;
}

// Frames the envelope again, reads it back, and returns its canonical bytes.
std::string round_trip(const flocke::proto::Envelope& envelope) {
  const std::string before = canonical(envelope);
  try {
    std::string framed;
    // The default cap: re-encoding may grow a record (map entries gain their defaults).
    flocke::framing::append_record(envelope, framed);
    flocke::framing::RecordReader reader;
    reader.feed(bytes_of(framed));
    flocke::proto::Envelope again;
    if (!reader.next(again)) fail("a re-framed envelope is not one whole record");
    if (reader.partial()) fail("bytes are left after a re-framed envelope");
    if (canonical(again) != before) fail("an envelope changed across serialise and parse");
  } catch (const flocke::Error& e) {
    fail(std::string("a re-framed envelope was refused: ") + e.what());
  }
  return before;
}

struct Outcome {
  std::vector<std::string> records;        // canonical bytes of each envelope read
  std::optional<flocke::ErrorKind> error;  // what stopped the reading, if anything
  bool partial = false;                    // an unfinished record at the end
  bool operator==(const Outcome&) const = default;
};

// Reads `stream` fed in pieces of `piece_sizes` (cycled; empty: one piece), as a
// connection does: records until the stream ends or the first error.
Outcome decode(Bytes stream, Bytes piece_sizes) {
  if (std::all_of(piece_sizes.begin(), piece_sizes.end(), [](auto s) { return s == 0; }))
    piece_sizes = {};  // only empty feeds would never get through the stream
  Outcome out;
  flocke::framing::RecordReader reader(kMaxRecordBytes);
  flocke::proto::Envelope envelope;
  std::size_t at = 0;
  for (std::size_t turn = 0;; ++turn) {
    const std::size_t left = stream.size() - at;
    const std::size_t size =
        piece_sizes.empty() ? left
                            : std::min<std::size_t>(piece_sizes[turn % piece_sizes.size()], left);
    reader.feed(stream.subspan(at, size));
    at += size;
    for (;;) {
      bool got = false;
      try {
        got = reader.next(envelope);
      } catch (const flocke::Error& e) {
        if (e.kind() != flocke::ErrorKind::kTooLarge && e.kind() != flocke::ErrorKind::kCorrupt)
          fail(std::string("unexpected error kind: ") + e.what());
        out.error = e.kind();
        return out;
      }
      if (!got) break;
      out.records.push_back(round_trip(envelope));
      if (reader.records_read() != out.records.size()) fail("records_read() miscounts");
    }
    if (at == stream.size()) break;
  }
  out.partial = reader.partial();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);  // invalid UTF-8 is logged at every parse
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Bytes input(data, size);
  if (input.empty()) return 0;
  const std::size_t k = std::min<std::size_t>(input[0] % 16, input.size() - 1);
  const Bytes piece_sizes = input.subspan(1, k);
  const Bytes stream = input.subspan(1 + k);
  const Outcome pieces = decode(stream, piece_sizes);
  if (!piece_sizes.empty() && !(pieces == decode(stream, {})))
    fail("the stream decodes differently in pieces than whole");
  return 0;
}
