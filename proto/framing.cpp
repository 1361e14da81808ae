// Length-prefixed records.
#include "proto/framing.h"

#include <cstring>

#include "proto/error.h"

namespace flocke::framing {

std::array<std::uint8_t, kHeaderBytes> encode_header(std::uint32_t length) {
  return {static_cast<std::uint8_t>(length >> 24), static_cast<std::uint8_t>(length >> 16),
          static_cast<std::uint8_t>(length >> 8), static_cast<std::uint8_t>(length)};
}

std::uint32_t decode_header(std::span<const std::uint8_t, kHeaderBytes> h) {
  return (std::uint32_t{h[0]} << 24) | (std::uint32_t{h[1]} << 16) | (std::uint32_t{h[2]} << 8) |
         std::uint32_t{h[3]};
}

void append_record(const google::protobuf::MessageLite& message, std::string& out,
                   std::uint32_t max_record_bytes) {
  const std::size_t size = message.ByteSizeLong();
  if (size > max_record_bytes) {
    throw Error(ErrorKind::kTooLarge, "a record of " + std::to_string(size) +
                                          " bytes is over the limit of " +
                                          std::to_string(max_record_bytes));
  }
  const auto header = encode_header(static_cast<std::uint32_t>(size));
  out.append(reinterpret_cast<const char*>(header.data()), header.size());
  const std::size_t at = out.size();
  out.resize(at + size);
  if (!message.SerializeToArray(out.data() + at, static_cast<int>(size))) {
    out.resize(at - header.size());
    throw Error(ErrorKind::kInvalidArgument, "the record's message does not serialise");
  }
}

void RecordReader::feed(std::span<const std::uint8_t> bytes) {
  // Drop what was consumed before growing, so the buffer holds at most one record plus
  // the bytes just fed.
  if (consumed_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + consumed_, buffered_ - consumed_);
    buffered_ -= consumed_;
    consumed_ = 0;
  }
  if (buffer_.size() < buffered_ + bytes.size()) buffer_.resize(buffered_ + bytes.size());
  if (!bytes.empty()) std::memcpy(buffer_.data() + buffered_, bytes.data(), bytes.size());
  buffered_ += bytes.size();
}

bool RecordReader::next(google::protobuf::MessageLite& message) {
  const std::size_t available = buffered_ - consumed_;
  if (available < kHeaderBytes) return false;
  const auto* at = reinterpret_cast<const std::uint8_t*>(buffer_.data() + consumed_);
  const std::uint32_t length = decode_header(std::span<const std::uint8_t, kHeaderBytes>(at, 4));
  if (length > max_record_bytes_) {
    throw Error(ErrorKind::kTooLarge, "record " + std::to_string(records_) + " announces " +
                                          std::to_string(length) + " bytes, over the limit of " +
                                          std::to_string(max_record_bytes_));
  }
  if (available - kHeaderBytes < length) return false;
  if (!message.ParseFromArray(at + kHeaderBytes, static_cast<int>(length))) {
    throw Error(ErrorKind::kCorrupt, "record " + std::to_string(records_) + " (" +
                                         std::to_string(length) + " bytes) does not parse as " +
                                         message.GetTypeName());
  }
  consumed_ += kHeaderBytes + length;
  ++records_;
  return true;
}

}  // namespace flocke::framing
