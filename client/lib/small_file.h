// Small text files of the spools (a session's meta, an offline folder's origin and
// markers), written as brain files are: a temporary file, fsync, rename, fsync of the
// folder, so a power cut leaves the old file or the new one, never an empty one.
#pragma once

#include <filesystem>
#include <string>

namespace flocke::client {

// Error(kIo) naming the file if it cannot be written or synced.
void write_small_file(const std::filesystem::path& path, const std::string& text);
// Error(kNotFound) naming the file if there is none.
std::string read_small_file(const std::filesystem::path& path);
// fsync of a file written and closed elsewhere (a telemetry file); Error(kIo) on failure.
void sync_file(const std::filesystem::path& path);

}  // namespace flocke::client
