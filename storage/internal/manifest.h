// A version's canonical content: the BrainState header (everything but the tensors,
// serialised deterministically) and, per tensor in order, its name, element type and
// count and the hashes of its chunks. The version id hashes these bytes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "proto/brain_state.pb.h"
#include "storage/chunk_store.h"

namespace flocke::storage {

enum class TensorType : std::uint8_t { kFloat = 1, kInt64 = 2, kWord = 3 };

struct TensorEntry {
  std::string name;
  TensorType type = TensorType::kFloat;
  std::uint64_t count = 0;
  std::vector<ChunkHash> chunks;
};

struct Manifest {
  std::string header;  // proto::BrainState without tensors
  std::vector<TensorEntry> tensors;
};

std::vector<std::uint8_t> encode_manifest(const Manifest& manifest);
// Throws StorageError(kCorrupt) on malformed bytes.
Manifest decode_manifest(std::span<const std::uint8_t> bytes);

// A tensor's values as little-endian bytes, and back.
TensorType tensor_type(const proto::Tensor& tensor);
std::uint64_t tensor_count(const proto::Tensor& tensor);
void tensor_bytes(const proto::Tensor& tensor, std::vector<std::uint8_t>& out);
void fill_tensor(TensorType type, std::uint64_t count, std::span<const std::uint8_t> bytes,
                 proto::Tensor& tensor);

}  // namespace flocke::storage
