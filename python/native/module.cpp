// flocke._native: the C++ half of `import flocke` (python/flocke/__init__.py is the rest).
#include "bindings.h"

PYBIND11_MODULE(_native, m) {
  m.doc() = "Flocke's client library and brain, bound from C++ (use `import flocke`).";
  flocke::python::bind_errors(m);
  flocke::python::bind_state(m);
  flocke::python::bind_brain(m);
  flocke::python::bind_client(m);
}
