// Brain files: round trip, replacement without leftovers, and errors that name the file.
#include "client/lib/brain_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>
#include <vector>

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
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.pb"), std::string::npos);
  }
  const auto garbage = folder_ / "garbage.pb";
  std::ofstream(garbage) << "this is not a brain";
  EXPECT_THROW(read_brain_file(garbage), Error);
}

TEST_F(BrainFile, ABrainOfAnotherTopologyIsAnErrorNamingTheFile) {
  const auto path = folder_ / "small.pb";
  BrainConfig small;
  small.preset = "freenove-232";
  write_brain_file(path, save_brain_state(Brain(small)));
  try {
    load_brain_file(path, BrainConfig{});  // freenove-560
    FAIL() << "restored a 232-neuron brain as a 560";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("small.pb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("freenove-232"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_brain_file(path, small).network().topology().preset.name, "freenove-232");
}

TEST_F(BrainFile, UnwritableFolderIsAnErrorAndTouchesNothing) {
  const auto path = folder_ / "no-such-folder" / "brain.pb";
  EXPECT_THROW(write_brain_file(path, save_brain_state(Brain(BrainConfig{}))), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

proto::Tensor& tensor_named(proto::BrainState& state, const std::string& name) {
  for (auto& t : *state.mutable_tensors()) {
    if (t.name() == name) return t;
  }
  throw std::logic_error("no tensor " + name);
}

// A state that restore would refuse (a non-finite value, a wrong shape) is never written:
// the error names the tensor, and the brain file that was there stays as it was.
TEST_F(BrainFile, AStateRestoreWouldRefuseIsNotWrittenAndTheOldFileStays) {
  const auto path = folder_ / "brain.pb";
  const proto::BrainState good = save_brain_state(Brain(BrainConfig{}));
  write_brain_file(path, good);
  proto::BrainState nan = good;
  tensor_named(nan, "snn.v").set_floats(3, std::numeric_limits<float>::quiet_NaN());
  proto::BrainState short_weights = good;
  tensor_named(short_weights, "cerebellum.pf_weight").mutable_floats()->RemoveLast();
  proto::BrainState infinite = good;
  tensor_named(infinite, "gate.competence").set_floats(0, std::numeric_limits<float>::infinity());
  for (const auto& [bad, tensor] :
       {std::pair{&nan, "snn.v"}, std::pair{&short_weights, "cerebellum.pf_weight"},
        std::pair{&infinite, "gate.competence"}}) {
    try {
      write_brain_file(path, *bad);
      FAIL() << "wrote a brain with a bad " << tensor;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
      EXPECT_NE(std::string(e.what()).find(tensor), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("brain.pb"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_brain_file(path).SerializeAsString(), good.SerializeAsString());
  }
}

// Two threads (two sessions of one process) saving to the same path at once: every write
// succeeds, and the file is always one of the two brains whole.
TEST_F(BrainFile, TwoWritersOfOnePathNeverCollide) {
  const auto path = folder_ / "shared.pb";
  BrainConfig other;
  other.seed = 2;
  const std::array<proto::BrainState, 2> states{save_brain_state(Brain(BrainConfig{})),
                                                save_brain_state(Brain(other))};
  std::array<int, 2> failures{};
  std::vector<std::thread> writers;
  for (int w = 0; w < 2; ++w) {
    writers.emplace_back([&, w] {
      for (int i = 0; i < 50; ++i) {
        try {
          write_brain_file(path, states[w]);
        } catch (const Error&) {
          ++failures[w];
        }
      }
    });
  }
  for (auto& t : writers) t.join();
  EXPECT_EQ(failures[0] + failures[1], 0);
  const std::string final_bytes = read_brain_file(path).SerializeAsString();
  EXPECT_TRUE(final_bytes == states[0].SerializeAsString() ||
              final_bytes == states[1].SerializeAsString());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder_)) ++files;
  EXPECT_EQ(files, 1) << "temporary files were left behind";
}

// A brain file for a folder that is not there is an error naming the file, not a silent
// success or a crash.
TEST_F(BrainFile, AFolderThatIsNotThereIsNotFoundNamingTheFile) {
  try {
    write_brain_file(folder_ / "gone" / "brain.pb", save_brain_state(Brain(BrainConfig{})));
    FAIL() << "wrote into a folder that does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNotFound);
    EXPECT_NE(std::string(e.what()).find("gone"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flocke
