// Chunk storage: SHA-256 naming (OpenSSL libcrypto), zstd payloads, XOR deltas.
#include "storage/internal/chunk_store.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cstring>

#include "proto/error.h"

namespace flocke::storage {
namespace {
constexpr int kZstdLevel = 3;
}  // namespace

ChunkHash sha256(std::span<const std::uint8_t> bytes) {
  ChunkHash hash{};
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), hash.data(), &length, EVP_sha256(), nullptr) != 1 ||
      length != hash.size()) {
    throw Error(ErrorKind::kIo, "SHA-256 failed (OpenSSL)");
  }
  return hash;
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex(2 * bytes.size(), '0');
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    hex[2 * i] = kDigits[bytes[i] >> 4];
    hex[2 * i + 1] = kDigits[bytes[i] & 15];
  }
  return hex;
}

ChunkStore::ChunkStore(Database& db)
    : db_(db), cctx_(ZSTD_createCCtx()), dctx_(ZSTD_createDCtx()) {}

ChunkStore::~ChunkStore() {
  ZSTD_freeCCtx(cctx_);
  ZSTD_freeDCtx(dctx_);
}

void ChunkStore::compress(std::span<const std::uint8_t> plain, std::vector<std::uint8_t>& out) {
  out.resize(ZSTD_compressBound(plain.size()));
  const std::size_t n =
      ZSTD_compressCCtx(cctx_, out.data(), out.size(), plain.data(), plain.size(), kZstdLevel);
  if (ZSTD_isError(n)) throw Error(ErrorKind::kIo, std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
}

ChunkStore::Record ChunkStore::record(const ChunkHash& hash) {
  auto q = db_.cached("SELECT depth, plain_size, generation, previous FROM chunks WHERE hash = ?");
  q->bind_blob(1, hash);
  Record r;
  if (!q->step()) return r;
  r.found = true;
  r.depth = static_cast<int>(q->column_int(0));
  r.plain_size = q->column_int(1);
  r.generation = q->column_int(2);
  const auto previous = q->column_blob_view(3);
  if (previous.size() == r.previous.size()) {
    std::copy(previous.begin(), previous.end(), r.previous.begin());
    r.has_previous = true;
  }
  return r;
}

// Skip-deltas (as Subversion's FSFS stores revisions): the piece of generation g in a
// lineage is delta'd against the one of generation g & (g - 1), found by walking back
// along `previous`, so a read follows at most log2(g) + 1 deltas while most deltas are
// still against a recent piece. Without the walk's pieces (retention removed them), the
// previous piece itself is the base.
std::optional<ChunkStore::Base> ChunkStore::skip_base(const ChunkHash& previous,
                                                      std::size_t plain_size) {
  const Record p = record(previous);
  if (!p.found || p.plain_size != static_cast<std::int64_t>(plain_size)) return std::nullopt;
  const std::int64_t generation = p.generation + 1;
  const std::int64_t target = generation & (generation - 1);
  Base base{previous, p.depth, generation};
  Record at = p;
  ChunkHash at_hash = previous;
  while (at.generation > target && at.has_previous) {
    const ChunkHash back = at.previous;
    const Record r = record(back);
    if (!r.found || r.plain_size != p.plain_size || r.generation >= at.generation) break;
    at = r;
    at_hash = back;
  }
  if (at.generation <= target) base = Base{at_hash, at.depth, generation};
  if (base.depth >= kMaxDeltaDepth) return std::nullopt;
  return base;
}

namespace {
// out = a ^ b over n bytes (out may be a), a machine word at a time.
void xor_of(std::uint8_t* out, const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    x ^= y;
    std::memcpy(out + i, &x, 8);
  }
  for (; i < n; ++i) out[i] = a[i] ^ b[i];
}
}  // namespace

void ChunkStore::remember_base(const ChunkHash& hash, std::span<const std::uint8_t> plain) {
  if (base_cache_.count(hash)) return;
  base_cache_.emplace(hash, std::vector<std::uint8_t>(plain.begin(), plain.end()));
  base_cache_order_.push_back(hash);
  base_cache_bytes_ += plain.size();
  while (base_cache_bytes_ > kBaseCacheBytes && !base_cache_order_.empty()) {
    const auto oldest = base_cache_.find(base_cache_order_.front());
    base_cache_bytes_ -= oldest->second.size();
    base_cache_.erase(oldest);
    base_cache_order_.pop_front();
  }
}

ChunkHash ChunkStore::put(std::span<const std::uint8_t> plain, const ChunkHash* previous) {
  // Most pieces of a new version equal the parent's: no hashing, no lookup. (`previous`
  // is always a piece of a stored parent, so it is on disk even if the cache also holds
  // pieces of a rolled-back push.)
  if (previous) {
    const auto cached = base_cache_.find(*previous);
    if (cached != base_cache_.end() && cached->second.size() == plain.size() &&
        std::memcmp(cached->second.data(), plain.data(), plain.size()) == 0) {
      return *previous;
    }
  }
  const ChunkHash hash = sha256(plain);
  if (record(hash).found) {
    remember_base(hash, plain);
    return hash;
  }

  const std::vector<std::uint8_t>* payload = nullptr;
  std::optional<Base> delta_base;
  bool whole_compressed = false;
  if (previous) {
    if (const auto base = skip_base(*previous, plain.size())) {
      const std::vector<std::uint8_t>* base_bytes = &base_plain_;
      if (const auto cached = base_cache_.find(base->hash); cached != base_cache_.end()) {
        base_bytes = &cached->second;
      } else {
        base_plain_.clear();
        get(base->hash, base_plain_);
      }
      xor_buffer_.resize(plain.size());
      xor_of(xor_buffer_.data(), base_bytes->data(), plain.data(), plain.size());
      compress(xor_buffer_, delta_);
      // A delta under a quarter of the plain bytes beats any whole piece of brain state
      // (floats compress to 60-90 %); otherwise compress the whole and keep the smaller.
      const bool small = 4 * delta_.size() < plain.size();
      if (!small) {
        compress(plain, scratch_);
        whole_compressed = true;
      }
      if (small || delta_.size() < scratch_.size()) {
        payload = &delta_;
        delta_base = base;
      }
    }
  }
  if (!payload) {
    if (!whole_compressed) compress(plain, scratch_);
    payload = &scratch_;
  }
  auto insert = db_.cached(
      "INSERT INTO chunks (hash, base, depth, plain_size, payload, generation, previous) VALUES "
      "(?, ?, ?, ?, ?, ?, ?)");
  insert->bind_blob(1, hash);
  if (delta_base) {
    insert->bind_blob(2, delta_base->hash);
  } else {
    insert->bind_null(2);
  }
  insert->bind(3, static_cast<std::int64_t>(delta_base ? delta_base->depth + 1 : 0))
      .bind(4, static_cast<std::int64_t>(plain.size()))
      .bind_blob(5, *payload)
      .bind(6, delta_base ? delta_base->generation : std::int64_t{0});
  if (delta_base && previous) {
    insert->bind_blob(7, *previous);
  } else {
    insert->bind_null(7);
  }
  insert->run();
  remember_base(hash, plain);
  return hash;
}

std::vector<ChunkHash> ChunkStore::put_pieces(std::span<const std::uint8_t> bytes,
                                              const std::vector<ChunkHash>* previous) {
  std::vector<ChunkHash> hashes;
  hashes.reserve((bytes.size() + kChunkBytes - 1) / kChunkBytes);
  for (std::size_t at = 0, i = 0; at < bytes.size(); at += kChunkBytes, ++i) {
    const auto piece = bytes.subspan(at, std::min<std::size_t>(kChunkBytes, bytes.size() - at));
    hashes.push_back(put(piece, previous && i < previous->size() ? &(*previous)[i] : nullptr));
  }
  return hashes;
}

void ChunkStore::reconstruct(const ChunkHash& hash, std::vector<std::uint8_t>& plain,
                             int depth_left) {
  auto q = db_.cached("SELECT base, plain_size, payload FROM chunks WHERE hash = ?");
  q->bind_blob(1, hash);
  if (!q->step()) throw Error(ErrorKind::kNotFound, "chunk " + to_hex(hash) + " is missing");
  const bool is_delta = !q->column_is_null(0);
  const auto plain_size = static_cast<std::size_t>(q->column_int(1));
  if (is_delta) {
    if (depth_left <= 0)
      throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": delta chain too long");
    const auto base_blob = q->column_blob_view(0);
    ChunkHash base{};
    if (base_blob.size() != base.size())
      throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": bad base");
    std::copy(base_blob.begin(), base_blob.end(), base.begin());
    const auto payload = q->column_blob(2);
    reconstruct(base, plain, depth_left - 1);
    if (plain.size() != plain_size)
      throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": base size differs");
    delta_.resize(plain_size);
    const std::size_t n =
        ZSTD_decompressDCtx(dctx_, delta_.data(), delta_.size(), payload.data(), payload.size());
    if (ZSTD_isError(n) || n != plain_size)
      throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": payload does not decompress");
    xor_of(plain.data(), plain.data(), delta_.data(), plain_size);
    return;
  }
  const auto payload = q->column_blob_view(2);
  plain.resize(plain_size);
  const std::size_t n =
      ZSTD_decompressDCtx(dctx_, plain.data(), plain.size(), payload.data(), payload.size());
  if (ZSTD_isError(n) || n != plain_size)
    throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": payload does not decompress");
}

void ChunkStore::get(const ChunkHash& hash, std::vector<std::uint8_t>& out) {
  reconstruct(hash, read_plain_, kMaxDeltaDepth);
  if (sha256(read_plain_) != hash)
    throw Error(ErrorKind::kCorrupt, "chunk " + to_hex(hash) + " does not match its hash");
  out.insert(out.end(), read_plain_.begin(), read_plain_.end());
}

bool ChunkStore::verify(const ChunkHash& hash) {
  try {
    std::vector<std::uint8_t> plain;
    get(hash, plain);
    return true;
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kCorrupt || e.kind() == ErrorKind::kNotFound) return false;
    throw;
  }
}

}  // namespace flocke::storage
