// Manifest encoding and the tensor <-> bytes mapping.
#include "storage/internal/manifest.h"

#include <bit>
#include <climits>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "proto/error.h"

namespace flocke::storage {
namespace {

static_assert(std::endian::native == std::endian::little, "the chunk format is little-endian");
constexpr std::string_view kMagicFormat1 = "flocke-manifest-1\n";
constexpr std::string_view kMagicFormat2 = "flocke-manifest-2\n";

template <typename T>
void put(std::vector<std::uint8_t>& out, T value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

Error corrupt(const std::string& what) { return Error(ErrorKind::kCorrupt, "manifest " + what); }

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
    if (n > bytes_.size() - at_) throw corrupt("is truncated");
    const auto s = bytes_.subspan(at_, n);
    at_ += n;
    return s;
  }
  std::vector<ChunkHash> hashes(std::size_t n) {
    if (n > (bytes_.size() - at_) / sizeof(ChunkHash)) throw corrupt("is truncated");
    const auto bytes = take(n * sizeof(ChunkHash));
    std::vector<ChunkHash> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::memcpy(out[i].data(), bytes.data() + i * sizeof(ChunkHash), sizeof(ChunkHash));
    }
    return out;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::size_t value_width(TensorType type) {
  return type == TensorType::kFloat ? sizeof(float) : sizeof(std::int64_t);
}

std::vector<std::uint8_t> encode_manifest(const Manifest& m) {
  std::vector<std::uint8_t> out;
  out.reserve(kMagicFormat2.size() + m.header.size() + 32 * m.tensors.size() +
              sizeof(ChunkHash) * m.stream_chunks.size() + 16);
  for (char c : kMagicFormat2) out.push_back(static_cast<std::uint8_t>(c));
  put<std::uint32_t>(out, m.piece_bytes);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.header.size()));
  out.insert(out.end(), m.header.begin(), m.header.end());
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.tensors.size()));
  for (const TensorEntry& t : m.tensors) {
    put<std::uint16_t>(out, static_cast<std::uint16_t>(t.name.size()));
    out.insert(out.end(), t.name.begin(), t.name.end());
    put<std::uint8_t>(out, static_cast<std::uint8_t>(t.type));
    put<std::uint64_t>(out, t.count);
  }
  put<std::uint32_t>(out, static_cast<std::uint32_t>(m.stream_chunks.size()));
  for (const ChunkHash& h : m.stream_chunks) out.insert(out.end(), h.begin(), h.end());
  return out;
}

Manifest decode_manifest(std::span<const std::uint8_t> bytes) {
  Reader r(bytes);
  Manifest m;
  const auto magic = r.take(kMagicFormat2.size());
  if (std::memcmp(magic.data(), kMagicFormat2.data(), magic.size()) == 0) {
    m.format = 2;
  } else if (std::memcmp(magic.data(), kMagicFormat1.data(), magic.size()) == 0) {
    m.format = 1;
  } else {
    throw corrupt("has no magic");
  }
  if (m.format == 2) {
    m.piece_bytes = r.get<std::uint32_t>();
    if (m.piece_bytes < 1024 || m.piece_bytes > (16u << 20) ||
        (m.piece_bytes & (m.piece_bytes - 1))) {
      throw corrupt("has a piece size of " + std::to_string(m.piece_bytes) + " bytes");
    }
  }
  const auto header = r.take(r.get<std::uint32_t>());
  m.header.assign(header.begin(), header.end());
  const auto n = r.get<std::uint32_t>();
  std::uint64_t stream_bytes = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    TensorEntry t;
    const auto name = r.take(r.get<std::uint16_t>());
    t.name.assign(name.begin(), name.end());
    const auto type = r.get<std::uint8_t>();
    if (type < 1 || type > 3) throw corrupt(": tensor " + t.name + " has an unknown type");
    t.type = static_cast<TensorType>(type);
    t.count = r.get<std::uint64_t>();
    if (t.count > static_cast<std::uint64_t>(INT32_MAX)) {
      throw corrupt(": tensor " + t.name + " has too many values");
    }
    stream_bytes += t.count * value_width(t.type);
    if (m.format == 1) t.chunks = r.hashes(r.get<std::uint32_t>());
    m.tensors.push_back(std::move(t));
  }
  if (m.format == 2) {
    m.stream_chunks = r.hashes(r.get<std::uint32_t>());
    if (m.stream_chunks.size() != (stream_bytes + m.piece_bytes - 1) / m.piece_bytes) {
      throw corrupt("lists " + std::to_string(m.stream_chunks.size()) + " chunks for " +
                    std::to_string(stream_bytes) + " bytes of tensors");
    }
  }
  if (!r.done()) throw corrupt("has trailing bytes");
  return m;
}

TensorType tensor_type(const proto::Tensor& t) {
  const int kinds = (t.floats_size() > 0) + (t.ints_size() > 0) + (t.words_size() > 0);
  if (kinds > 1) {
    throw Error(ErrorKind::kInvalidArgument,
                "tensor '" + t.name() +
                    "' holds values of more than one type (floats, ints, words): a tensor "
                    "holds one");
  }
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

void append_tensor_bytes(const proto::Tensor& t, std::vector<std::uint8_t>& out) {
  const auto append = [&out](const void* data, std::size_t n) {
    if (n == 0) return;
    const auto* p = static_cast<const std::uint8_t*>(data);
    out.insert(out.end(), p, p + n);
  };
  switch (tensor_type(t)) {
    case TensorType::kInt64: append(t.ints().data(), t.ints_size() * sizeof(std::int64_t)); break;
    case TensorType::kWord: append(t.words().data(), t.words_size() * sizeof(std::uint64_t)); break;
    case TensorType::kFloat: append(t.floats().data(), t.floats_size() * sizeof(float)); break;
  }
}

void fill_tensor(TensorType type, std::uint64_t count, std::span<const std::uint8_t> bytes,
                 proto::Tensor& t) {
  const std::size_t width = value_width(type);
  if (count > static_cast<std::uint64_t>(INT32_MAX) || bytes.size() != count * width) {
    throw Error(ErrorKind::kCorrupt, "tensor " + t.name() + " has the wrong size");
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
