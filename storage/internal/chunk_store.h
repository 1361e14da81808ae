// Content-addressed chunks: byte strings named by their SHA-256, stored zstd-compressed,
// either whole or as the XOR delta against a base chunk (the same piece of an earlier
// version of its lineage, chosen as skip-deltas so a read follows few deltas), so a
// version that changes values in place stores little more than what changed. Every read
// is verified against the hash.
#pragma once

#include <zstd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "storage/internal/database.h"

namespace flocke::storage {

using ChunkHash = std::array<std::uint8_t, 32>;

ChunkHash sha256(std::span<const std::uint8_t> bytes);
std::string to_hex(std::span<const std::uint8_t> bytes);

// Piece size: a version's tensor stream is cut into pieces of this many bytes (the last is
// shorter). 64 KiB: a freenove-560 brain is three pieces, a go2 brain nine; smaller pieces
// cost a row and a hash each and zstd less context (16 KiB stored 2-4 % more).
inline constexpr std::uint32_t kChunkBytes = 64 * 1024;
// A delta chain is at most this long, so a read decompresses at most this many pieces
// (skip-deltas keep chains near log2 of a lineage's length, far below it).
inline constexpr int kMaxDeltaDepth = 24;

class ChunkStore {
 public:
  explicit ChunkStore(Database& db);
  ~ChunkStore();
  ChunkStore(const ChunkStore&) = delete;
  ChunkStore& operator=(const ChunkStore&) = delete;

  // Stores `plain` unless a chunk of that hash exists. With `previous` (the same piece of
  // the parent version, of the same size), keeps the XOR delta against a skip-delta base
  // of its lineage when that is smaller than the whole compressed piece. Call inside a
  // write transaction. A piece equal to a `previous` this store wrote lately is
  // recognised without hashing.
  ChunkHash put(std::span<const std::uint8_t> plain, const ChunkHash* previous);
  // Cuts `bytes` into kChunkBytes pieces and puts each, with the same piece of `previous`
  // where there is one; empty bytes are no pieces.
  std::vector<ChunkHash> put_pieces(std::span<const std::uint8_t> bytes,
                                    const std::vector<ChunkHash>* previous);

  // Appends the chunk's plain bytes to `out`; throws Error(kCorrupt) when the
  // bytes do not hash to `hash` or cannot be decompressed, kNotFound when it is missing.
  void get(const ChunkHash& hash, std::vector<std::uint8_t>& out);

  // Reads one chunk and checks its hash; false if it does not verify.
  bool verify(const ChunkHash& hash);

 private:
  // What put() needs to know of a stored chunk.
  struct Record {
    bool found = false;
    int depth = 0;  // delta steps down to a whole chunk
    std::int64_t plain_size = 0;
    std::int64_t generation = 0;  // pieces before it in its lineage (0: stored whole)
    bool has_previous = false;
    ChunkHash previous{};  // the lineage's piece before it
  };
  Record record(const ChunkHash& hash);
  struct Base {
    ChunkHash hash;
    int depth;                // of the base
    std::int64_t generation;  // of the piece to be stored on it
  };
  std::optional<Base> skip_base(const ChunkHash& previous, std::size_t plain_size);

  struct HashOfHash {
    std::size_t operator()(const ChunkHash& h) const {
      std::size_t v;
      std::memcpy(&v, h.data(), sizeof v);
      return v;
    }
  };
  // The plain bytes of chunks this store wrote lately, as delta bases for the next
  // version's pieces (a session's push deltas against the previous push). Reads never use
  // it: they always verify what is on disk.
  static constexpr std::size_t kBaseCacheBytes = 8u << 20;

  void reconstruct(const ChunkHash& hash, std::vector<std::uint8_t>& plain, int depth_left);
  void compress(std::span<const std::uint8_t> plain, std::vector<std::uint8_t>& out);
  void remember_base(const ChunkHash& hash, std::span<const std::uint8_t> plain);

  std::unordered_map<ChunkHash, std::vector<std::uint8_t>, HashOfHash> base_cache_;
  std::deque<ChunkHash> base_cache_order_;
  std::size_t base_cache_bytes_ = 0;
  Database& db_;
  ZSTD_CCtx* cctx_;
  ZSTD_DCtx* dctx_;
  // Buffers kept between calls, so a push or a read allocates little.
  std::vector<std::uint8_t> scratch_, delta_, base_plain_, xor_buffer_, read_plain_;
};

}  // namespace flocke::storage
