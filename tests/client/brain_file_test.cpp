// Brain files: round trip, replacement without leftovers, and errors that name the file.
#include "client/brain_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/brain.h"
#include "core/brain_state.h"

namespace flocke {
namespace {

class BrainFile : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("flocke-brain-file-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path folder_;
};

TEST_F(BrainFile, WrittenBrainReadsBackIdentically) {
  const proto::BrainState state = save_brain_state(Brain(BrainConfig{}));
  const auto path = folder_ / "brain.pb";
  write_brain_file(path, state);
  EXPECT_EQ(read_brain_file(path).SerializeAsString(), state.SerializeAsString());
}

TEST_F(BrainFile, RewriteReplacesTheOldBrainAndLeavesNoTemporaryFile) {
  const auto path = folder_ / "brain.pb";
  Brain brain(BrainConfig{});
  write_brain_file(path, save_brain_state(brain));
  brain.end_session();
  write_brain_file(path, save_brain_state(brain));
  EXPECT_EQ(read_brain_file(path).counters().session_count(), 1u);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder_)) ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(BrainFile, MissingOrGarbageFileIsAnErrorNamingIt) {
  const auto missing = folder_ / "nope.pb";
  try {
    read_brain_file(missing);
    FAIL() << "read a missing file";
  } catch (const BrainFileError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.pb"), std::string::npos);
  }
  const auto garbage = folder_ / "garbage.pb";
  std::ofstream(garbage) << "this is not a brain";
  EXPECT_THROW(read_brain_file(garbage), BrainFileError);
}

TEST_F(BrainFile, ABrainOfAnotherTopologyIsAnErrorNamingTheFile) {
  const auto path = folder_ / "small.pb";
  BrainConfig small;
  small.preset = "freenove-232";
  write_brain_file(path, save_brain_state(Brain(small)));
  try {
    load_brain_file(path, BrainConfig{});  // freenove-560
    FAIL() << "restored a 232-neuron brain as a 560";
  } catch (const BrainFileError& e) {
    EXPECT_NE(std::string(e.what()).find("small.pb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("freenove-232"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_brain_file(path, small).network().topology().preset.name, "freenove-232");
}

TEST_F(BrainFile, UnwritableFolderIsAnErrorAndTouchesNothing) {
  const auto path = folder_ / "no-such-folder" / "brain.pb";
  EXPECT_THROW(write_brain_file(path, save_brain_state(Brain(BrainConfig{}))), BrainFileError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace flocke
