// Telemetry files: FrameBatch records, each framed as [u32 big-endian length][FrameBatch]
// by proto/framing.h, the wire's framing. Written in batches of up to 100 frames; a record
// cut off anywhere, in its header or its message, is an error when read.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "proto/error.h"
#include "proto/frame.pb.h"

namespace flocke {

class FrameFileWriter {
 public:
  explicit FrameFileWriter(const std::filesystem::path& path, int frames_per_batch = 100);
  ~FrameFileWriter();  // flushes the last batch (errors then are lost: call close())
  FrameFileWriter(const FrameFileWriter&) = delete;
  FrameFileWriter& operator=(const FrameFileWriter&) = delete;

  void add(const proto::Frame& frame);
  // Writes the pending batch and closes the file; throws Error on failure.
  void close();

 private:
  void write_batch();
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  int frames_per_batch_;
  proto::FrameBatch batch_;
  std::string buffer_;
};

// Reads every batch of a telemetry file.
std::vector<proto::FrameBatch> read_frame_file(const std::filesystem::path& path);

}  // namespace flocke
