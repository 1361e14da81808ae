// A version's canonical content: the BrainState header (everything but the tensors,
// serialised deterministically), the tensor table (name, element type and count of each,
// in order) and the hashes of the chunks of the tensors' bytes. Format 2 cuts the
// tensors' bytes, concatenated in order, into one stream of pieces of piece_bytes, so small
// tensors share a chunk and a version's changes land in a few pieces; format 1 (schema 2
// stores) gave every tensor pieces of its own and is still read. A version's content hash
// is the SHA-256 of these bytes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "proto/brain_state.pb.h"
#include "storage/internal/chunk_store.h"

namespace flocke::storage {

enum class TensorType : std::uint8_t { kFloat = 1, kInt64 = 2, kWord = 3 };

struct TensorEntry {
  std::string name;
  TensorType type = TensorType::kFloat;
  std::uint64_t count = 0;
  std::vector<ChunkHash> chunks;  // format 1 only: the tensor's own pieces
};

struct Manifest {
  int format = 2;
  std::uint32_t piece_bytes = kChunkBytes;  // format 2: the stream's piece size
  std::string header;                       // proto::BrainState without tensors
  std::vector<TensorEntry> tensors;
  std::vector<ChunkHash> stream_chunks;  // format 2: the pieces of all tensors' bytes
};

// Encodes format 2 (the only one written).
std::vector<std::uint8_t> encode_manifest(const Manifest& manifest);
// Decodes format 1 or 2; throws Error(kCorrupt) on malformed bytes.
Manifest decode_manifest(std::span<const std::uint8_t> bytes);

// Bytes per value: 4 for floats, 8 for ints and words.
std::size_t value_width(TensorType type);
// The tensor's one value type; Error(kInvalidArgument) naming it when it holds
// values of more than one type (the manifest keeps one, so the rest would be lost).
TensorType tensor_type(const proto::Tensor& tensor);
std::uint64_t tensor_count(const proto::Tensor& tensor);
// Appends the tensor's values to `out` as little-endian bytes.
void append_tensor_bytes(const proto::Tensor& tensor, std::vector<std::uint8_t>& out);
// Sets the tensor's values from little-endian bytes; kCorrupt if the size is wrong.
void fill_tensor(TensorType type, std::uint64_t count, std::span<const std::uint8_t> bytes,
                 proto::Tensor& tensor);

}  // namespace flocke::storage
