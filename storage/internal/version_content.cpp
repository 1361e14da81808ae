// Version content: tensors as one chunked stream, and the manifest.
#include "storage/internal/version_content.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/unknown_field_set.h>

#include "proto/error.h"

namespace flocke::storage {
namespace {

// The state without its tensors, copied field by field (with any fields this build does
// not know): copying the whole message and then clearing its tensors copied every value
// first, which was most of a push's time.
std::string header_bytes(const proto::BrainState& state) {
  using google::protobuf::FieldDescriptor;
  proto::BrainState header;
  const auto* from = state.GetReflection();
  const auto* to = header.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  from->ListFields(state, &fields);
  for (const FieldDescriptor* f : fields) {
    if (f->number() == proto::BrainState::kTensorsFieldNumber) continue;
    if (f->is_repeated()) {  // none today; the slow way keeps it right if one comes
      header.CopyFrom(state);
      header.clear_tensors();
      return header.SerializeAsString();
    }
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32:
        to->SetInt32(&header, f, from->GetInt32(state, f));
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        to->SetInt64(&header, f, from->GetInt64(state, f));
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        to->SetUInt32(&header, f, from->GetUInt32(state, f));
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        to->SetUInt64(&header, f, from->GetUInt64(state, f));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        to->SetDouble(&header, f, from->GetDouble(state, f));
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        to->SetFloat(&header, f, from->GetFloat(state, f));
        break;
      case FieldDescriptor::CPPTYPE_BOOL: to->SetBool(&header, f, from->GetBool(state, f)); break;
      case FieldDescriptor::CPPTYPE_ENUM:
        to->SetEnumValue(&header, f, from->GetEnumValue(state, f));
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        to->SetString(&header, f, from->GetString(state, f));
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        to->MutableMessage(&header, f)->CopyFrom(from->GetMessage(state, f));
        break;
    }
  }
  to->MutableUnknownFields(&header)->MergeFrom(from->GetUnknownFields(state));
  std::string bytes;
  if (!header.SerializeToString(&bytes)) {
    throw Error(ErrorKind::kInvalidArgument, "state does not serialise");
  }
  return bytes;
}

}  // namespace

VersionContent store_content(ChunkStore& chunks, const proto::BrainState& state,
                             const VersionContent* parent, std::vector<std::uint8_t>& stream) {
  VersionContent c;
  c.manifest.header = header_bytes(state);
  std::size_t stream_bytes = 0;
  for (const proto::Tensor& t : state.tensors()) {
    c.manifest.tensors.push_back(TensorEntry{t.name(), tensor_type(t), tensor_count(t), {}});
    stream_bytes += c.manifest.tensors.back().count * value_width(c.manifest.tensors.back().type);
  }
  stream.clear();
  stream.reserve(stream_bytes);
  for (const proto::Tensor& t : state.tensors()) append_tensor_bytes(t, stream);
  // The parent's pieces are bases only where they hold the same bytes' places: its
  // format-2 stream (a format-1 parent's pieces are per tensor).
  const bool same_layout = parent && parent->manifest.format == 2 &&
                           parent->manifest.piece_bytes == c.manifest.piece_bytes;
  c.manifest.stream_chunks =
      chunks.put_pieces(stream, same_layout ? &parent->manifest.stream_chunks : nullptr);
  c.manifest_bytes = encode_manifest(c.manifest);
  c.manifest_chunks =
      chunks.put_pieces(c.manifest_bytes, parent ? &parent->manifest_chunks : nullptr);
  c.content_hash = to_hex(sha256(c.manifest_bytes));
  return c;
}

VersionContent load_manifest_pieces(ChunkStore& chunks, std::vector<ChunkHash> manifest_chunks) {
  VersionContent c;
  c.manifest_chunks = std::move(manifest_chunks);
  for (const ChunkHash& h : c.manifest_chunks) chunks.get(h, c.manifest_bytes);
  c.manifest = decode_manifest(c.manifest_bytes);
  c.content_hash = to_hex(sha256(c.manifest_bytes));
  return c;
}

proto::BrainState load_state(ChunkStore& chunks, const Manifest& manifest) {
  proto::BrainState state;
  if (!state.ParseFromString(manifest.header)) {
    throw Error(ErrorKind::kCorrupt, "header does not parse");
  }
  std::vector<std::uint8_t> stream;
  std::size_t at = 0;
  if (manifest.format == 2) {
    // A bad piece is reported with the tensors it holds.
    for (std::size_t i = 0; i < manifest.stream_chunks.size(); ++i) {
      try {
        chunks.get(manifest.stream_chunks[i], stream);
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::kCorrupt && e.kind() != ErrorKind::kNotFound) throw;
        std::string names;
        std::size_t offset = 0;
        for (const TensorEntry& t : manifest.tensors) {
          const std::size_t end = offset + t.count * value_width(t.type);
          const std::size_t piece = manifest.piece_bytes;
          if (end > i * piece && offset < (i + 1) * piece) {
            names += (names.empty() ? "" : ", ") + t.name;
          }
          offset = end;
        }
        throw Error(ErrorKind::kCorrupt, "tensor " + names + ": " + e.what());
      }
    }
  }
  std::vector<std::uint8_t> own;
  for (const TensorEntry& t : manifest.tensors) {
    proto::Tensor* tensor = state.add_tensors();
    tensor->set_name(t.name);
    const std::size_t bytes = t.count * value_width(t.type);
    try {
      if (manifest.format == 2) {
        if (bytes > stream.size() - at) {
          throw Error(ErrorKind::kCorrupt, "the stream ends early");
        }
        fill_tensor(t.type, t.count, {stream.data() + at, bytes}, *tensor);
        at += bytes;
      } else {
        own.clear();
        for (const ChunkHash& h : t.chunks) chunks.get(h, own);
        fill_tensor(t.type, t.count, own, *tensor);
      }
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kCorrupt && e.kind() != ErrorKind::kNotFound) throw;
      throw Error(ErrorKind::kCorrupt, "tensor " + t.name + ": " + e.what());
    }
  }
  if (manifest.format == 2 && at != stream.size()) {
    throw Error(ErrorKind::kCorrupt, "the tensor stream has trailing bytes");
  }
  return state;
}

}  // namespace flocke::storage
