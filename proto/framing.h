// Length-prefixed framing, the same on the wire and in telemetry files: each record is
// [u32 big-endian length][serialised message]. The length is checked against a cap before
// any of the message is awaited or parsed, so a bad peer or file cannot make us allocate.
#pragma once

#include <google/protobuf/message_lite.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace flocke::framing {

inline constexpr std::size_t kHeaderBytes = 4;
// Default cap on one record: far above a go2 brain state (~0.3 MB) or a frame batch.
inline constexpr std::uint32_t kDefaultMaxRecordBytes = 64u << 20;

std::array<std::uint8_t, kHeaderBytes> encode_header(std::uint32_t length);
std::uint32_t decode_header(std::span<const std::uint8_t, kHeaderBytes> header);

// Appends [length][message] to `out`. Error(kTooLarge) when the message is over the cap.
void append_record(const google::protobuf::MessageLite& message, std::string& out,
                   std::uint32_t max_record_bytes = kDefaultMaxRecordBytes);

// Splits a byte stream into records, whatever pieces it arrives in.
class RecordReader {
 public:
  explicit RecordReader(std::uint32_t max_record_bytes = kDefaultMaxRecordBytes)
      : max_record_bytes_(max_record_bytes) {}

  void feed(std::span<const std::uint8_t> bytes);
  // Parses the next whole record into `message`; false while none is complete. Throws
  // Error(kTooLarge) as soon as a header announces more than the cap, and Error(kCorrupt)
  // when a whole record does not parse.
  bool next(google::protobuf::MessageLite& message);
  // Bytes of an unfinished record (a cut-off header or message) are waiting.
  bool partial() const { return buffered_ > consumed_; }
  std::size_t records_read() const { return records_; }

 private:
  std::uint32_t max_record_bytes_;
  std::string buffer_;
  std::size_t buffered_ = 0;
  std::size_t consumed_ = 0;
  std::size_t records_ = 0;
};

}  // namespace flocke::framing
