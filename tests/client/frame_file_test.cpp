// Telemetry files: frames come back in order, in batches, and a truncated file is an error.
#include "client/frame_file.h"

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
  {
    FrameFileWriter writer(path, 10);
    proto::Frame frame;
    for (int i = 0; i < 10; ++i) writer.add(frame);
    writer.close();
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
  try {
    read_frame_file(path);
    FAIL() << "read a truncated file";
  } catch (const FrameFileError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated.bin"), std::string::npos);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace flocke
