// Wire messages as Python values: a flocke.Record (a dict whose keys are also attributes)
// per message, made from the message's descriptor, so every message of api.proto has its
// Python form without a line per field.
#pragma once

#include <google/protobuf/message.h>
#include <pybind11/pybind11.h>

namespace flocke::python {

// Fields by their proto names: integers as int, enums by name, bytes as bytes, nested
// messages as Records, repeated fields as lists and maps as dicts.
pybind11::object to_record(const google::protobuf::Message& message);

}  // namespace flocke::python
