// Version ids, like git commit ids over a tree: the SHA-256 of a commit object that names
// the brain, the content's hash, the parents in order, the author, the session and the
// message, and never a clock. So history only grows (the same content on another parent
// is another version), and a retried push is the same version. Stores of schema 2 named
// versions by the brain and the manifest alone; those ids stay, verified the old way.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/brain_registry.h"

namespace flocke::storage {

// How a version's id was made (the versions.id_scheme column).
enum class IdScheme : int { kBrainAndManifest = 1, kCommitObject = 2 };

struct CommitObject {
  std::string_view brain;
  std::string_view content_hash;  // 64 hex digits
  const std::vector<std::string>& parents;
  const Author& author;
  std::optional<std::int64_t> session;
  std::string_view message;
};

std::string commit_version_id(const CommitObject& commit);
std::string brain_and_manifest_version_id(std::string_view brain,
                                          std::span<const std::uint8_t> manifest);

}  // namespace flocke::storage
