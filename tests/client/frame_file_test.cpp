// Telemetry files: frames come back in order, in batches, and a truncated file is an error.
#include "client/lib/frame_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace flocke {
namespace {

std::filesystem::path temporary(const char* name) {
  return std::filesystem::temp_directory_path() /
         (std::string(name) + "-" + std::to_string(::getpid()));
}

// One batch of ten empty frames.
void write_one_batch(const std::filesystem::path& path) {
  FrameFileWriter writer(path, 10);
  proto::Frame frame;
  for (int i = 0; i < 10; ++i) writer.add(frame);
  writer.close();
}

TEST(FrameFile, FramesComeBackInOrderInBatches) {
  const auto path = temporary("frames.bin");
  {
    FrameFileWriter writer(path, 100);
    proto::Frame frame;
    for (int i = 0; i < 250; ++i) {
      frame.set_sequence(static_cast<std::uint64_t>(i));
      frame.set_dopamine(0.001f * static_cast<float>(i));
      writer.add(frame);
    }
    writer.close();
  }
  const auto batches = read_frame_file(path);
  ASSERT_EQ(batches.size(), 3u);
  EXPECT_EQ(batches[2].first_sequence(), 200u);
  EXPECT_EQ(batches[2].frames_size(), 50);
  std::uint64_t expected = 0;
  for (const auto& batch : batches) {
    for (const auto& frame : batch.frames()) EXPECT_EQ(frame.sequence(), expected++);
  }
  std::filesystem::remove(path);
}

TEST(FrameFile, TruncatedFileIsAnErrorNamingIt) {
  const auto path = temporary("truncated.bin");
  write_one_batch(path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
  try {
    read_frame_file(path);
    FAIL() << "read a truncated file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated.bin"), std::string::npos);
  }
  std::filesystem::remove(path);
}

// A record header cut off after 1-3 of its 4 bytes (a writer killed mid-write) is an error,
// not a silent end of the file that drops the frames after it.
TEST(FrameFile, ACutOffRecordHeaderIsAnErrorNotAnEnd) {
  const auto path = temporary("cut-header.bin");
  write_one_batch(path);
  for (int extra = 1; extra <= 3; ++extra) {
    std::filesystem::resize_file(path, std::filesystem::file_size(path) + 1);
    try {
      read_frame_file(path);
      FAIL() << extra << " bytes of a header were read as the end of the file";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kCorrupt);
      EXPECT_NE(std::string(e.what()).find("cut-header.bin"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(path);
}

TEST(FrameFile, AMissingFileIsNotFound) {
  try {
    read_frame_file(temporary("no-such-telemetry.bin"));
    FAIL() << "read a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNotFound);
  }
}

}  // namespace
}  // namespace flocke
