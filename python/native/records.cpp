// A message's fields walked by reflection into a flocke.Record.
#include "records.h"

namespace flocke::python {
namespace {

namespace py = pybind11;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

py::object record_class() {
  // Fetched once; flocke/__init__.py imports flocke.records before the native module runs.
  static py::object cls = py::module_::import("flocke.records").attr("Record");
  return cls;
}

constexpr int kSingular = -1;

// Field `f` of `m`: its value, or with an index its index-th value (a repeated field).
py::object value_of(const Message& m, const Reflection& r, const FieldDescriptor* f,
                    int i = kSingular) {
  const bool one = i == kSingular;
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      return py::int_(one ? r.GetInt32(m, f) : r.GetRepeatedInt32(m, f, i));
    case FieldDescriptor::CPPTYPE_INT64:
      return py::int_(one ? r.GetInt64(m, f) : r.GetRepeatedInt64(m, f, i));
    case FieldDescriptor::CPPTYPE_UINT32:
      return py::int_(one ? r.GetUInt32(m, f) : r.GetRepeatedUInt32(m, f, i));
    case FieldDescriptor::CPPTYPE_UINT64:
      return py::int_(one ? r.GetUInt64(m, f) : r.GetRepeatedUInt64(m, f, i));
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return py::float_(one ? r.GetDouble(m, f) : r.GetRepeatedDouble(m, f, i));
    case FieldDescriptor::CPPTYPE_FLOAT:
      return py::float_(one ? r.GetFloat(m, f) : r.GetRepeatedFloat(m, f, i));
    case FieldDescriptor::CPPTYPE_BOOL:
      return py::bool_(one ? r.GetBool(m, f) : r.GetRepeatedBool(m, f, i));
    case FieldDescriptor::CPPTYPE_ENUM:
      return py::str((one ? r.GetEnum(m, f) : r.GetRepeatedEnum(m, f, i))->name());
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string s = one ? r.GetString(m, f) : r.GetRepeatedString(m, f, i);
      if (f->type() == FieldDescriptor::TYPE_BYTES) return py::bytes(s);
      return py::str(s);
    }
    case FieldDescriptor::CPPTYPE_MESSAGE:
      return to_record(one ? r.GetMessage(m, f) : r.GetRepeatedMessage(m, f, i));
  }
  return py::none();
}

}  // namespace

py::object to_record(const Message& message) {
  const auto* descriptor = message.GetDescriptor();
  const Reflection& r = *message.GetReflection();
  py::dict fields;
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* f = descriptor->field(i);
    if (f->is_map()) {  // repeated entries of (key, value)
      py::dict map;
      for (int k = 0; k < r.FieldSize(message, f); ++k) {
        const Message& entry = r.GetRepeatedMessage(message, f, k);
        const Reflection& er = *entry.GetReflection();
        const auto* ed = entry.GetDescriptor();
        map[value_of(entry, er, ed->field(0))] = value_of(entry, er, ed->field(1));
      }
      fields[py::str(f->name())] = map;
    } else if (f->is_repeated()) {
      py::list list;
      for (int k = 0; k < r.FieldSize(message, f); ++k) list.append(value_of(message, r, f, k));
      fields[py::str(f->name())] = list;
    } else if (f->real_containing_oneof() && !r.HasField(message, f)) {
      continue;  // an unset member of a oneof is absent, not a default
    } else {
      fields[py::str(f->name())] = value_of(message, r, f);
    }
  }
  return record_class()(fields);
}

}  // namespace flocke::python
