// Brain file reading and atomic, durable writing.
#include "client/lib/brain_file.h"

#include <string>

#include "client/lib/env.h"
#include "core/brain_state.h"

namespace flocke {

proto::BrainState read_brain_file(const std::filesystem::path& path, client::Env& env) {
  std::string bytes;
  try {
    bytes = env.read_file(path);
  } catch (const Error& e) {
    const bool missing = e.kind() == ErrorKind::kNotFound;
    throw Error(e.kind(),
                path.string() + (missing ? ": no such brain file" : ": cannot open brain file"));
  }
  proto::BrainState state;
  if (!state.ParseFromString(bytes) || state.format_version() == 0) {
    throw Error(ErrorKind::kCorrupt, path.string() + ": not a brain file (no valid BrainState)");
  }
  return state;
}

void require_brain_file_folder(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw Error(ErrorKind::kNotFound,
                path.string() + ": cannot save a brain there: no folder " + folder.string());
  }
}

// Through the client's Env: a temporary file of its own, fsync, rename, fsync of the folder,
// so a reader or a crash sees the old brain or the new one, never half.
void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state,
                      client::Env& env) {
  try {
    check_brain_state(state);
  } catch (const Error& e) {
    throw Error(e.kind(), path.string() + ": not written: " + e.what());
  }
  std::string bytes;
  if (!state.SerializeToString(&bytes))
    throw Error(ErrorKind::kIo, path.string() + ": cannot serialise brain state");
  try {
    env.write_file_durably(path, bytes);
  } catch (const Error& e) {
    throw Error(e.kind(), std::string("brain file: ") + e.what());
  }
}

Brain load_brain_file(const std::filesystem::path& path, const BrainConfig& config) {
  const proto::BrainState state = read_brain_file(path);
  try {
    return restore_brain(state, config);
  } catch (const Error& e) {
    throw Error(e.kind(), path.string() + ": " + e.what());
  }
}

}  // namespace flocke
