// Telemetry file writing and reading, on the shared record framing (proto/framing.h).
#include "client/lib/frame_file.h"

#include <cerrno>
#include <cstring>

#include "proto/framing.h"

namespace flocke {

FrameFileWriter::FrameFileWriter(const std::filesystem::path& path, int frames_per_batch)
    : path_(path), frames_per_batch_(frames_per_batch) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    throw Error(errno == ENOENT ? ErrorKind::kNotFound : ErrorKind::kIo,
                path.string() + ": cannot create telemetry file: " + std::strerror(errno));
  }
}

FrameFileWriter::~FrameFileWriter() {
  try {
    close();
  } catch (const Error&) {
  }
}

void FrameFileWriter::add(const proto::Frame& frame) {
  if (batch_.frames_size() == 0) batch_.set_first_sequence(frame.sequence());
  *batch_.add_frames() = frame;
  if (batch_.frames_size() >= frames_per_batch_) write_batch();
}

void FrameFileWriter::write_batch() {
  if (batch_.frames_size() == 0 || !file_) return;
  buffer_.clear();
  framing::append_record(batch_, buffer_);
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw Error(ErrorKind::kIo,
                path_.string() + ": cannot write telemetry: " + std::strerror(errno));
  }
  batch_.Clear();
}

void FrameFileWriter::close() {
  if (!file_) return;
  write_batch();
  const bool failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed) {
    throw Error(ErrorKind::kIo,
                path_.string() + ": cannot close telemetry file: " + std::strerror(errno));
  }
}

std::vector<proto::FrameBatch> read_frame_file(const std::filesystem::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    throw Error(errno == ENOENT ? ErrorKind::kNotFound : ErrorKind::kIo,
                path.string() + ": cannot open telemetry file: " + std::strerror(errno));
  }
  std::vector<proto::FrameBatch> batches;
  framing::RecordReader reader;
  std::vector<std::uint8_t> block(1 << 16);
  try {
    while (true) {
      const std::size_t n = std::fread(block.data(), 1, block.size(), file);
      reader.feed({block.data(), n});
      proto::FrameBatch batch;
      while (reader.next(batch)) batches.push_back(std::move(batch));
      if (n < block.size()) break;
    }
  } catch (const Error& e) {
    std::fclose(file);
    throw Error(ErrorKind::kCorrupt, path.string() + ": " + e.what());
  }
  const bool read_failed = std::ferror(file) != 0;
  std::fclose(file);
  if (read_failed) throw Error(ErrorKind::kIo, path.string() + ": cannot read telemetry file");
  if (reader.partial()) {
    throw Error(ErrorKind::kCorrupt, path.string() + ": ends inside record " +
                                         std::to_string(reader.records_read()) +
                                         " (cut off: truncated or corrupt telemetry)");
  }
  return batches;
}

}  // namespace flocke
