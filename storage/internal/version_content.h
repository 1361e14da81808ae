// A version's content in the chunk store, and the way back. The tensors' bytes, in order,
// are one stream cut into pieces, each stored as the XOR delta against the parent's piece
// at the same place when that is smaller (a session changes values in place, so the
// delta is mostly zeros); the manifest is stored as pieces too, delta'd against the
// parent's manifest.
#pragma once

#include <string>
#include <vector>

#include "proto/brain_state.pb.h"
#include "storage/internal/chunk_store.h"
#include "storage/internal/manifest.h"

namespace flocke::storage {

struct VersionContent {
  Manifest manifest;
  std::vector<std::uint8_t> manifest_bytes;
  std::vector<ChunkHash> manifest_chunks;  // the pieces manifest_bytes are stored as
  std::string content_hash;                // hex SHA-256 of manifest_bytes
};

// Stores the state's content (inside a write transaction); `parent`, if given, supplies
// the delta bases; `stream` is scratch the caller keeps between pushes. The state must
// have passed the registry's checks.
VersionContent store_content(ChunkStore& chunks, const proto::BrainState& state,
                             const VersionContent* parent, std::vector<std::uint8_t>& stream);
// Reads and decodes a manifest from its pieces; kCorrupt if they do not verify or decode.
VersionContent load_manifest_pieces(ChunkStore& chunks, std::vector<ChunkHash> manifest_chunks);
// The state a manifest describes; kCorrupt naming the tensor when a piece is bad.
proto::BrainState load_state(ChunkStore& chunks, const Manifest& manifest);

}  // namespace flocke::storage
