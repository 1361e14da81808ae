// The frame record's layout, computed once from proto::Frame's descriptor, and its filling.
#include "frame_table.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "core/body_conventions.h"

namespace flocke::python {
namespace {

namespace py = pybind11;
using google::protobuf::FieldDescriptor;

struct Column {
  const FieldDescriptor* field;
  std::size_t offset;
  std::size_t bytes;
  const char* numpy_format;  // of one element
  int width;                 // 1, or kMotorCount for a repeated field
};

struct Layout {
  std::vector<Column> columns;
  std::size_t record_bytes = 0;
};

const Layout& layout() {
  static const Layout built = [] {
    Layout l;
    const auto* descriptor = proto::Frame::descriptor();
    for (int i = 0; i < descriptor->field_count(); ++i) {
      const FieldDescriptor* f = descriptor->field(i);
      Column c{f, l.record_bytes, 0, nullptr, f->is_repeated() ? kMotorCount : 1};
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_UINT64: c.bytes = 8, c.numpy_format = "<u8"; break;
        case FieldDescriptor::CPPTYPE_DOUBLE: c.bytes = 8, c.numpy_format = "<f8"; break;
        case FieldDescriptor::CPPTYPE_FLOAT: c.bytes = 4, c.numpy_format = "<f4"; break;
        case FieldDescriptor::CPPTYPE_BOOL: c.bytes = 1, c.numpy_format = "?"; break;
        default: continue;  // bytes: the spike bits
      }
      l.record_bytes += c.bytes * static_cast<std::size_t>(c.width);
      l.columns.push_back(c);
    }
    return l;
  }();
  return built;
}

}  // namespace

py::dtype FrameTable::dtype() {
  const Layout& l = layout();
  py::list names, formats, offsets;
  for (const Column& c : l.columns) {
    names.append(c.field->name());
    // "(12,)<f4" for an array; not std::string's operator+, where GCC 12's -Wrestrict misfires.
    char format[32];
    if (c.width == 1)
      std::snprintf(format, sizeof format, "%s", c.numpy_format);
    else
      std::snprintf(format, sizeof format, "(%d,)%s", c.width, c.numpy_format);
    formats.append(py::str(format));
    offsets.append(c.offset);
  }
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = formats;
  spec["offsets"] = offsets;
  spec["itemsize"] = l.record_bytes;
  return py::dtype::from_args(spec);
}

void FrameTable::reserve(std::size_t frames) {
  const std::size_t wanted = frames * layout().record_bytes;
  if (wanted <= capacity_bytes_) return;
  auto grown = std::make_unique_for_overwrite<std::byte[]>(wanted);
  if (used_bytes_ > 0) std::memcpy(grown.get(), bytes_.get(), used_bytes_);
  bytes_ = std::move(grown);
  capacity_bytes_ = wanted;
}

void FrameTable::add(const proto::Frame& frame) {
  const Layout& l = layout();
  if (used_bytes_ + l.record_bytes > capacity_bytes_)
    reserve(std::max<std::size_t>(64, 2 * size()));
  std::byte* record = bytes_.get() + used_bytes_;
  used_bytes_ += l.record_bytes;
  const auto& r = *proto::Frame::GetReflection();
  auto put = [](std::byte* at, auto value) { std::memcpy(at, &value, sizeof value); };
  for (const Column& c : l.columns) {
    std::byte* at = record + c.offset;
    if (c.width > 1) {  // the repeated fields are all float
      const int size = r.FieldSize(frame, c.field);
      for (int k = 0; k < c.width; ++k, at += 4)
        put(at, k < size ? r.GetRepeatedFloat(frame, c.field, k)
                         : std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    switch (c.field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_UINT64: put(at, r.GetUInt64(frame, c.field)); break;
      case FieldDescriptor::CPPTYPE_DOUBLE: put(at, r.GetDouble(frame, c.field)); break;
      case FieldDescriptor::CPPTYPE_FLOAT: put(at, r.GetFloat(frame, c.field)); break;
      case FieldDescriptor::CPPTYPE_BOOL: put(at, r.GetBool(frame, c.field)); break;
      default: break;
    }
  }
}

std::size_t FrameTable::size() const { return used_bytes_ / layout().record_bytes; }

py::array FrameTable::to_numpy() const {
  py::array out(dtype(), py::array::ShapeContainer{static_cast<py::ssize_t>(size())});
  if (used_bytes_ > 0) std::memcpy(out.mutable_data(), bytes_.get(), used_bytes_);
  return out;
}

}  // namespace flocke::python
