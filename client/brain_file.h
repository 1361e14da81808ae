// Brain files on disk: a serialised BrainState, written atomically and durably (temporary
// file, fsync, rename, fsync of the folder) so a crash or power cut never leaves half a
// brain: the old file or the new one.
#pragma once

#include <filesystem>
#include <stdexcept>

#include "core/brain.h"
#include "proto/brain_state.pb.h"

namespace flocke {

// A brain file that cannot be read or written; the message names the file and the problem.
class BrainFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

proto::BrainState read_brain_file(const std::filesystem::path& path);
void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state);
// Reads a brain file and restores it into `config`; a file of another topology, or with
// state a brain refuses, is a BrainFileError naming the file.
Brain load_brain_file(const std::filesystem::path& path, const BrainConfig& config);

}  // namespace flocke
