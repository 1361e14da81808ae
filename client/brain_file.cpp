// Brain file reading and atomic writing.
#include "client/brain_file.h"

#include <fstream>
#include <sstream>

namespace flocke {

proto::BrainState read_brain_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BrainFileError(path.string() + ": cannot open brain file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  proto::BrainState state;
  if (!state.ParseFromString(bytes.str()) || state.format_version() == 0) {
    throw BrainFileError(path.string() + ": not a brain file (no valid BrainState)");
  }
  return state;
}

void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out || !state.SerializeToOstream(&out)) {
      throw BrainFileError(temporary.string() + ": cannot write brain file");
    }
    out.flush();
    if (!out) throw BrainFileError(temporary.string() + ": cannot write brain file");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw BrainFileError(path.string() + ": cannot replace brain file: " + error.message());
}

}  // namespace flocke
