// Manifest encoding and the tensor <-> bytes mapping.
#include "storage/manifest.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "storage/storage_error.h"

namespace flocke::storage {
namespace {

static_assert(std::endian::native == std::endian::little, "the chunk format is little-endian");
constexpr std::string_view kMagic = "flocke-manifest-1\n";

template <typename T>
void put(std::vector<std::uint8_t>& out, T value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof(T)).data(), sizeof(T));
    return value;
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    if (n > bytes_.size() - at_)
      throw StorageError(StorageErrorKind::kCorrupt, "manifest is truncated");
    const auto s = bytes_.subspan(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::vector<std::uint8_t> encode_manifest(const Manifest& m) {
  std::vector<std::uint8_t> out;
  out.reserve(kMagic.size() + m.header.size() + 64 * m.tensors.size());
  for (char c : kMagic) out.push_back(static_cast<std::uint8_t>(c));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.header.size()));
  out.insert(out.end(), m.header.begin(), m.header.end());
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.tensors.size()));
  for (const TensorEntry& t : m.tensors) {
    put<std::uint16_t>(out, static_cast<std::uint16_t>(t.name.size()));
    out.insert(out.end(), t.name.begin(), t.name.end());
    put<std::uint8_t>(out, static_cast<std::uint8_t>(t.type));
    put<std::uint64_t>(out, t.count);
    put<std::uint32_t>(out, static_cast<std::uint32_t>(t.chunks.size()));
    for (const ChunkHash& h : t.chunks) out.insert(out.end(), h.begin(), h.end());
  }
  return out;
}

Manifest decode_manifest(std::span<const std::uint8_t> bytes) {
  Reader r(bytes);
  const auto magic = r.take(kMagic.size());
  if (std::memcmp(magic.data(), kMagic.data(), magic.size()) != 0)
    throw StorageError(StorageErrorKind::kCorrupt, "manifest has no magic");
  Manifest m;
  const auto header = r.take(r.get<std::uint32_t>());
  m.header.assign(header.begin(), header.end());
  const auto n = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < n; ++i) {
    TensorEntry t;
    const auto name = r.take(r.get<std::uint16_t>());
    t.name.assign(name.begin(), name.end());
    const auto type = r.get<std::uint8_t>();
    if (type < 1 || type > 3)
      throw StorageError(StorageErrorKind::kCorrupt,
                         "manifest: tensor " + t.name + " has an unknown type");
    t.type = static_cast<TensorType>(type);
    t.count = r.get<std::uint64_t>();
    const auto chunks = r.get<std::uint32_t>();
    const auto hashes = r.take(static_cast<std::size_t>(chunks) * sizeof(ChunkHash));
    t.chunks.resize(chunks);
    for (std::uint32_t c = 0; c < chunks; ++c)
      std::memcpy(t.chunks[c].data(), hashes.data() + c * sizeof(ChunkHash), sizeof(ChunkHash));
    m.tensors.push_back(std::move(t));
  }
  if (!r.done()) throw StorageError(StorageErrorKind::kCorrupt, "manifest has trailing bytes");
  return m;
}

TensorType tensor_type(const proto::Tensor& t) {
  if (t.ints_size() > 0) return TensorType::kInt64;
  if (t.words_size() > 0) return TensorType::kWord;
  return TensorType::kFloat;
}

std::uint64_t tensor_count(const proto::Tensor& t) {
  switch (tensor_type(t)) {
    case TensorType::kInt64: return static_cast<std::uint64_t>(t.ints_size());
    case TensorType::kWord: return static_cast<std::uint64_t>(t.words_size());
    case TensorType::kFloat: return static_cast<std::uint64_t>(t.floats_size());
  }
  return 0;
}

void tensor_bytes(const proto::Tensor& t, std::vector<std::uint8_t>& out) {
  const auto append = [&out](const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out.assign(p, p + n);
  };
  switch (tensor_type(t)) {
    case TensorType::kInt64: append(t.ints().data(), t.ints_size() * sizeof(std::int64_t)); break;
    case TensorType::kWord: append(t.words().data(), t.words_size() * sizeof(std::uint64_t)); break;
    case TensorType::kFloat: append(t.floats().data(), t.floats_size() * sizeof(float)); break;
  }
}

void fill_tensor(TensorType type, std::uint64_t count, std::span<const std::uint8_t> bytes,
                 proto::Tensor& t) {
  const std::size_t width = type == TensorType::kFloat ? sizeof(float) : sizeof(std::int64_t);
  if (count > bytes.size() / width || bytes.size() != count * width ||
      count > static_cast<std::uint64_t>(INT32_MAX)) {
    throw StorageError(StorageErrorKind::kCorrupt, "tensor " + t.name() + " has the wrong size");
  }
  const int n = static_cast<int>(count);
  if (n == 0) return;  // an empty tensor (memcpy to a null data pointer is undefined)
  switch (type) {
    case TensorType::kFloat:
      t.mutable_floats()->Resize(n, 0.0f);
      std::memcpy(t.mutable_floats()->mutable_data(), bytes.data(), bytes.size());
      break;
    case TensorType::kInt64:
      t.mutable_ints()->Resize(n, 0);
      std::memcpy(t.mutable_ints()->mutable_data(), bytes.data(), bytes.size());
      break;
    case TensorType::kWord:
      t.mutable_words()->Resize(n, 0);
      std::memcpy(t.mutable_words()->mutable_data(), bytes.data(), bytes.size());
      break;
  }
}

}  // namespace flocke::storage
