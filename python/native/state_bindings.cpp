// flocke.State: a brain's saved state (proto::BrainState), its tensors numpy arrays that
// view the message's own storage, so a pull is not copied again and a change made through
// an array is what a push sends.
#include <pybind11/numpy.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <string>

#include "bindings.h"
#include "client/lib/brain_file.h"
#include "core/brain_state.h"
#include "proto/brain_state.pb.h"
#include "records.h"

namespace flocke::python {
namespace {

namespace py = pybind11;
using State = proto::BrainState;
using StatePtr = std::shared_ptr<State>;

// A view of a repeated field's values, kept alive by `owner` (the State object).
template <class T, class Field>
py::array view_of(Field& field, py::handle owner) {
  if (field.empty()) return py::array_t<T>(0);
  return py::array_t<T>({static_cast<py::ssize_t>(field.size())}, {sizeof(T)}, field.mutable_data(),
                        owner);
}

proto::Tensor& tensor_named(State& state, const std::string& name) {
  for (auto& t : *state.mutable_tensors())
    if (t.name() == name) return t;
  throw Error(ErrorKind::kNotFound, "the state has no tensor '" + name + "'");
}

py::array array_of(proto::Tensor& t, py::handle owner) {
  if (t.ints_size() > 0) return view_of<std::int64_t>(*t.mutable_ints(), owner);
  if (t.words_size() > 0) return view_of<std::uint64_t>(*t.mutable_words(), owner);
  return view_of<float>(*t.mutable_floats(), owner);
}

}  // namespace

void bind_state(py::module_& m) {
  py::class_<State, StatePtr>(m, "State", py::dynamic_attr(), R"(A brain's state, as a version
stores it. Tensors by name are numpy arrays over the state's own memory (state["snn.v"]):
change them in place and push. A pulled state has `version`, the version it is.)")
      .def_static(
          "from_bytes",
          [](const py::bytes& data) {
            auto s = std::make_shared<State>();
            if (!s->ParseFromString(std::string(data)))
              throw Error(ErrorKind::kCorrupt, "the bytes are not a serialised BrainState");
            return s;
          },
          "A state from its serialised bytes (to_bytes()).")
      .def_static(
          "read",
          [](const std::filesystem::path& path) {
            return std::make_shared<State>(read_brain_file(path));
          },
          py::arg("path"), "A brain file (flocke version pull --out, flocke-robot --save).")
      .def(
          "write",
          [](const State& s, const std::filesystem::path& path) { write_brain_file(path, s); },
          py::arg("path"), "Writes a brain file, atomically and durably.")
      .def("to_bytes", [](const State& s) { return py::bytes(s.SerializeAsString()); })
      .def(
          "copy", [](const State& s) { return std::make_shared<State>(s); },
          "A deep copy (its arrays are its own).")
      .def(
          "names",
          [](const State& s) {
            py::list names;
            for (const auto& t : s.tensors()) names.append(t.name());
            return names;
          },
          "The tensors' names, in the state's order.")
      .def("__len__", [](const State& s) { return s.tensors_size(); })
      .def("__contains__",
           [](const State& s, const std::string& name) {
             for (const auto& t : s.tensors())
               if (t.name() == name) return true;
             return false;
           })
      .def(
          "__getitem__",
          [](py::object self, const std::string& name) {
            return array_of(tensor_named(*self.cast<StatePtr>(), name), self);
          },
          py::arg("name"), "The tensor as a numpy array viewing the state (no copy).")
      .def(
          "__setitem__",
          [](State& s, const std::string& name, py::array values) {
            py::array target = array_of(tensor_named(s, name), py::none());
            if (values.size() != target.size())
              throw Error(ErrorKind::kInvalidArgument,
                          "tensor '" + name + "' holds " + std::to_string(target.size()) +
                              " values, not " + std::to_string(values.size()));
            py::module_::import("numpy").attr("copyto")(target, values.attr("reshape")(-1),
                                                        py::arg("casting") = "same_kind");
          },
          py::arg("name"), py::arg("values"), "Copies `values` into the tensor (same size).")
      .def_property_readonly(
          "tensors",
          [](py::object self) {
            py::dict out;
            for (auto& t : *self.cast<StatePtr>()->mutable_tensors())
              out[py::str(t.name())] = array_of(t, self);
            return out;
          },
          "Every tensor by name, as numpy arrays viewing the state.")
      .def_property_readonly("preset", [](const State& s) { return s.topology_preset(); })
      .def_property_readonly("fingerprint", [](const State& s) { return s.topology_fingerprint(); })
      .def_property_readonly("neuron_count", [](const State& s) { return s.neuron_count(); })
      .def_property_readonly("seed", [](const State& s) { return s.seed(); })
      .def_property_readonly("cpg", [](const State& s) { return s.cpg(); })
      .def_property_readonly("counters", [](const State& s) { return to_record(s.counters()); })
      .def_property_readonly("summary", [](const State& s) { return to_record(s.summary()); })
      .def(
          "check", [](const State& s) { check_brain_state(s); },
          "Raises InvalidArgument (naming the tensor) where a brain could not restore it.")
      .def("__eq__", [](const State& a,
                        const State& b) { return a.SerializeAsString() == b.SerializeAsString(); })
      .def("__repr__", [](const State& s) {
        return "<flocke.State " + s.topology_preset() + ", " + std::to_string(s.tensors_size()) +
               " tensors, " + std::to_string(s.counters().total_steps()) + " steps>";
      });
}

}  // namespace flocke::python
