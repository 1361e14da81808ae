// Telemetry file writing and reading.
#include "client/frame_file.h"

#include <array>
#include <cerrno>
#include <cstring>

namespace flocke {

FrameFileWriter::FrameFileWriter(const std::filesystem::path& path, int frames_per_batch)
    : path_(path), frames_per_batch_(frames_per_batch) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw FrameFileError(path.string() + ": cannot create telemetry file: " + std::strerror(errno));
}

FrameFileWriter::~FrameFileWriter() {
  try {
    close();
  } catch (const FrameFileError&) {
  }
}

void FrameFileWriter::add(const proto::Frame& frame) {
  if (batch_.frames_size() == 0) batch_.set_first_sequence(frame.sequence());
  *batch_.add_frames() = frame;
  if (batch_.frames_size() >= frames_per_batch_) write_batch();
}

void FrameFileWriter::write_batch() {
  if (batch_.frames_size() == 0 || !file_) return;
  batch_.SerializeToString(&buffer_);
  const auto size = static_cast<std::uint32_t>(buffer_.size());
  const std::array<unsigned char, 4> length{
      static_cast<unsigned char>(size >> 24), static_cast<unsigned char>(size >> 16),
      static_cast<unsigned char>(size >> 8), static_cast<unsigned char>(size)};
  if (std::fwrite(length.data(), 1, 4, file_) != 4 ||
      std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw FrameFileError(path_.string() + ": cannot write telemetry: " + std::strerror(errno));
  }
  batch_.Clear();
}

void FrameFileWriter::close() {
  if (!file_) return;
  write_batch();
  const bool failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed)
    throw FrameFileError(path_.string() + ": cannot close telemetry file: " + std::strerror(errno));
}

std::vector<proto::FrameBatch> read_frame_file(const std::filesystem::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) throw FrameFileError(path.string() + ": cannot open telemetry file");
  std::vector<proto::FrameBatch> batches;
  std::array<unsigned char, 4> length{};
  std::string buffer;
  while (std::fread(length.data(), 1, 4, file) == 4) {
    const std::uint32_t size = (std::uint32_t{length[0]} << 24) | (std::uint32_t{length[1]} << 16) |
                               (std::uint32_t{length[2]} << 8) | length[3];
    if (size > (64u << 20)) {
      std::fclose(file);
      throw FrameFileError(path.string() + ": telemetry record of " + std::to_string(size) +
                           " bytes is too large");
    }
    buffer.resize(size);
    proto::FrameBatch batch;
    if (std::fread(buffer.data(), 1, size, file) != size || !batch.ParseFromString(buffer)) {
      std::fclose(file);
      throw FrameFileError(path.string() + ": truncated or corrupt telemetry record " +
                           std::to_string(batches.size()));
    }
    batches.push_back(std::move(batch));
  }
  std::fclose(file);
  return batches;
}

}  // namespace flocke
