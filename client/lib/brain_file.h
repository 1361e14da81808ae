// Brain files on disk: a serialised BrainState, written atomically and durably through the
// client's Env (client/lib/env.h) so a crash or power cut never leaves half a brain: the
// old file or the new one.
#pragma once

#include <filesystem>
#include <string>

#include "client/lib/env.h"
#include "core/brain.h"
#include "proto/brain_state.pb.h"
#include "proto/error.h"

namespace flocke {

// Read through `env` (the spool's, for its end.brain).
proto::BrainState read_brain_file(const std::filesystem::path& path,
                                  client::Env& env = client::Env::standard());
// Refuses (kInvalidArgument, naming the tensor) a state that restore would refuse, and
// leaves the file that was there; two writers of one path never collide.
void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state,
                      client::Env& env = client::Env::standard());
// Reads a brain file and restores it into `config`; a file of another topology, or with
// state a brain refuses, is a Error naming the file.
Brain load_brain_file(const std::filesystem::path& path, const BrainConfig& config);
// Error(ErrorKind::kIo, kNotFound) unless the folder a brain file is to be written in exists:
// programs call it before a run, so a long run is not lost to a typo in --save.
void require_brain_file_folder(const std::filesystem::path& path);

}  // namespace flocke
