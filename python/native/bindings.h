// The module's parts, each binding one topic (module.cpp calls them in order).
#pragma once

#include <pybind11/pybind11.h>

namespace flocke::python {

void bind_errors(pybind11::module_& m);  // errors.cpp
void bind_state(pybind11::module_& m);   // state_bindings.cpp: flocke.State
void bind_brain(pybind11::module_& m);   // brain_bindings.cpp: Sensors, Brain, SyntheticBody
void bind_client(pybind11::module_& m);  // client_bindings.cpp: flocke.Client and its iterators

}  // namespace flocke::python
