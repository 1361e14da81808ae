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

py::object value_of(const Message& m, const Reflection& r, const FieldDescriptor* f, int index);

py::object scalar_of(const Message& m, const Reflection& r, const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32: return py::int_(r.GetInt32(m, f));
    case FieldDescriptor::CPPTYPE_INT64: return py::int_(r.GetInt64(m, f));
    case FieldDescriptor::CPPTYPE_UINT32: return py::int_(r.GetUInt32(m, f));
    case FieldDescriptor::CPPTYPE_UINT64: return py::int_(r.GetUInt64(m, f));
    case FieldDescriptor::CPPTYPE_DOUBLE: return py::float_(r.GetDouble(m, f));
    case FieldDescriptor::CPPTYPE_FLOAT: return py::float_(r.GetFloat(m, f));
    case FieldDescriptor::CPPTYPE_BOOL: return py::bool_(r.GetBool(m, f));
    case FieldDescriptor::CPPTYPE_ENUM: return py::str(r.GetEnum(m, f)->name());
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string s = r.GetString(m, f);
      if (f->type() == FieldDescriptor::TYPE_BYTES) return py::bytes(s);
      return py::str(s);
    }
    case FieldDescriptor::CPPTYPE_MESSAGE: return to_record(r.GetMessage(m, f));
  }
  return py::none();
}

py::object value_of(const Message& m, const Reflection& r, const FieldDescriptor* f, int i) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32: return py::int_(r.GetRepeatedInt32(m, f, i));
    case FieldDescriptor::CPPTYPE_INT64: return py::int_(r.GetRepeatedInt64(m, f, i));
    case FieldDescriptor::CPPTYPE_UINT32: return py::int_(r.GetRepeatedUInt32(m, f, i));
    case FieldDescriptor::CPPTYPE_UINT64: return py::int_(r.GetRepeatedUInt64(m, f, i));
    case FieldDescriptor::CPPTYPE_DOUBLE: return py::float_(r.GetRepeatedDouble(m, f, i));
    case FieldDescriptor::CPPTYPE_FLOAT: return py::float_(r.GetRepeatedFloat(m, f, i));
    case FieldDescriptor::CPPTYPE_BOOL: return py::bool_(r.GetRepeatedBool(m, f, i));
    case FieldDescriptor::CPPTYPE_ENUM: return py::str(r.GetRepeatedEnum(m, f, i)->name());
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string s = r.GetRepeatedString(m, f, i);
      if (f->type() == FieldDescriptor::TYPE_BYTES) return py::bytes(s);
      return py::str(s);
    }
    case FieldDescriptor::CPPTYPE_MESSAGE: return to_record(r.GetRepeatedMessage(m, f, i));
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
        map[scalar_of(entry, er, ed->field(0))] = scalar_of(entry, er, ed->field(1));
      }
      fields[py::str(f->name())] = map;
    } else if (f->is_repeated()) {
      py::list list;
      for (int k = 0; k < r.FieldSize(message, f); ++k) list.append(value_of(message, r, f, k));
      fields[py::str(f->name())] = list;
    } else if (f->real_containing_oneof() && !r.HasField(message, f)) {
      continue;  // an unset member of a oneof is absent, not a default
    } else {
      fields[py::str(f->name())] = scalar_of(message, r, f);
    }
  }
  return record_class()(fields);
}

}  // namespace flocke::python
