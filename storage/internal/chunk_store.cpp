// Chunk storage: SHA-256 naming (OpenSSL libcrypto), zstd payloads, XOR deltas.
#include "storage/chunk_store.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cstring>

#include "storage/storage_error.h"

namespace flocke::storage {
namespace {
constexpr int kZstdLevel = 3;
}  // namespace

ChunkHash sha256(std::span<const std::uint8_t> bytes) {
  ChunkHash hash{};
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), hash.data(), &length, EVP_sha256(), nullptr) != 1 ||
      length != hash.size()) {
    throw StorageError(StorageErrorKind::kIo, "SHA-256 failed (OpenSSL)");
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
  if (ZSTD_isError(n))
    throw StorageError(StorageErrorKind::kIo, std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
}

ChunkStore::Record ChunkStore::record(const ChunkHash& hash) {
  auto q = db_.cached("SELECT depth, plain_size FROM chunks WHERE hash = ?");
  q->bind_blob(1, hash);
  Record r;
  if (!q->step()) return r;
  r.found = true;
  r.depth = static_cast<int>(q->column_int(0));
  r.plain_size = q->column_int(1);
  return r;
}

namespace {
// a ^= b over n bytes, a machine word at a time.
void xor_into(std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    x ^= y;
    std::memcpy(a + i, &x, 8);
  }
  for (; i < n; ++i) a[i] ^= b[i];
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

ChunkHash ChunkStore::put(std::span<const std::uint8_t> plain, const ChunkHash* base) {
  // Most pieces of a new version equal the parent's: no hashing, no lookup. (A base is
  // always a piece of a stored parent, so it is on disk even if the cache also holds
  // pieces of a rolled-back push.)
  if (base) {
    const auto cached = base_cache_.find(*base);
    if (cached != base_cache_.end() && cached->second.size() == plain.size() &&
        std::memcmp(cached->second.data(), plain.data(), plain.size()) == 0) {
      return *base;
    }
  }
  const ChunkHash hash = sha256(plain);
  if (record(hash).found) {
    remember_base(hash, plain);
    return hash;
  }

  compress(plain, scratch_);
  const std::vector<std::uint8_t>* payload = &scratch_;
  const ChunkHash* delta_base = nullptr;
  int depth = 0;
  if (base) {
    const Record b = record(*base);
    if (b.found && b.plain_size == static_cast<std::int64_t>(plain.size()) &&
        b.depth < kMaxDeltaDepth) {
      base_plain_.clear();
      if (const auto cached = base_cache_.find(*base); cached != base_cache_.end()) {
        base_plain_ = cached->second;
      } else {
        get(*base, base_plain_);
      }
      xor_into(base_plain_.data(), plain.data(), plain.size());
      compress(base_plain_, delta_);
      if (2 * delta_.size() < scratch_.size()) {
        payload = &delta_;
        delta_base = base;
        depth = b.depth + 1;
      }
    }
  }
  auto insert = db_.cached(
      "INSERT INTO chunks (hash, base, depth, plain_size, payload) VALUES (?, ?, ?, ?, ?)");
  insert->bind_blob(1, hash);
  if (delta_base) {
    insert->bind_blob(2, *delta_base);
  } else {
    insert->bind_null(2);
  }
  insert->bind(3, static_cast<std::int64_t>(depth))
      .bind(4, static_cast<std::int64_t>(plain.size()))
      .bind_blob(5, *payload);
  insert->run();
  remember_base(hash, plain);
  return hash;
}

void ChunkStore::reconstruct(const ChunkHash& hash, std::vector<std::uint8_t>& plain,
                             int depth_left) {
  auto q = db_.cached("SELECT base, plain_size, payload FROM chunks WHERE hash = ?");
  q->bind_blob(1, hash);
  if (!q->step())
    throw StorageError(StorageErrorKind::kNotFound, "chunk " + to_hex(hash) + " is missing");
  const bool is_delta = !q->column_is_null(0);
  const auto plain_size = static_cast<std::size_t>(q->column_int(1));
  if (is_delta) {
    if (depth_left <= 0)
      throw StorageError(StorageErrorKind::kCorrupt,
                         "chunk " + to_hex(hash) + ": delta chain too long");
    const auto base_blob = q->column_blob_view(0);
    ChunkHash base{};
    if (base_blob.size() != base.size())
      throw StorageError(StorageErrorKind::kCorrupt, "chunk " + to_hex(hash) + ": bad base");
    std::copy(base_blob.begin(), base_blob.end(), base.begin());
    const auto payload = q->column_blob(2);
    reconstruct(base, plain, depth_left - 1);
    if (plain.size() != plain_size)
      throw StorageError(StorageErrorKind::kCorrupt,
                         "chunk " + to_hex(hash) + ": base size differs");
    delta_.resize(plain_size);
    const std::size_t n =
        ZSTD_decompressDCtx(dctx_, delta_.data(), delta_.size(), payload.data(), payload.size());
    if (ZSTD_isError(n) || n != plain_size)
      throw StorageError(StorageErrorKind::kCorrupt,
                         "chunk " + to_hex(hash) + ": payload does not decompress");
    xor_into(plain.data(), delta_.data(), plain_size);
    return;
  }
  const auto payload = q->column_blob_view(2);
  plain.resize(plain_size);
  const std::size_t n =
      ZSTD_decompressDCtx(dctx_, plain.data(), plain.size(), payload.data(), payload.size());
  if (ZSTD_isError(n) || n != plain_size)
    throw StorageError(StorageErrorKind::kCorrupt,
                       "chunk " + to_hex(hash) + ": payload does not decompress");
}

void ChunkStore::get(const ChunkHash& hash, std::vector<std::uint8_t>& out) {
  std::vector<std::uint8_t> plain;
  reconstruct(hash, plain, kMaxDeltaDepth);
  if (sha256(plain) != hash)
    throw StorageError(StorageErrorKind::kCorrupt,
                       "chunk " + to_hex(hash) + " does not match its hash");
  out.insert(out.end(), plain.begin(), plain.end());
}

bool ChunkStore::verify(const ChunkHash& hash) {
  try {
    std::vector<std::uint8_t> plain;
    get(hash, plain);
    return true;
  } catch (const StorageError& e) {
    if (e.kind() == StorageErrorKind::kCorrupt || e.kind() == StorageErrorKind::kNotFound)
      return false;
    throw;
  }
}

}  // namespace flocke::storage
