// The exception classes, made from one table of kinds, and the translator that raises them.
#include "bindings.h"

#include <array>
#include <cstdio>

#include "proto/error.h"

namespace flocke::python {
namespace {

namespace py = pybind11;

struct KindClass {
  ErrorKind kind;
  const char* name;
  const char* doc;
};

// Every ErrorKind once; the Python name is what a researcher catches.
constexpr std::array kKindClasses = {
    KindClass{ErrorKind::kInvalidArgument, "InvalidArgument",
              "Bad input: a name, a value out of range, a state that cannot be a brain."},
    KindClass{ErrorKind::kNotFound, "NotFound",
              "No such brain, version, ref, session, job, file or tensor."},
    KindClass{ErrorKind::kConflict, "Conflict",
              "A compare-and-swap lost (a push on a parent that is no longer head), or content "
              "that clashes with what is stored."},
    KindClass{ErrorKind::kCorrupt, "Corrupt", "Bytes that do not verify or do not parse."},
    KindClass{ErrorKind::kTooLarge, "TooLarge", "Over a size limit (a state, a frame, a name)."},
    KindClass{ErrorKind::kSchema, "SchemaError", "Written by a newer flocke."},
    KindClass{ErrorKind::kIo, "IoError", "The file system or the store could not read or write."},
    KindClass{ErrorKind::kUnavailable, "Unavailable",
              "The server cannot be reached, or it is busy for now: the same call may succeed "
              "later, and nothing of it was done."},
    KindClass{ErrorKind::kUnauthenticated, "Unauthorized", "No token, or a token nobody holds."},
    KindClass{ErrorKind::kPermissionDenied, "PermissionDenied",
              "The caller's role or grants do not allow this."},
    KindClass{ErrorKind::kProtocol, "ProtocolError", "A peer that does not speak Flocke's wire."},
    KindClass{ErrorKind::kLinkLost, "LinkLost",
              "The link to the server closed or went silent during the call: it may or may not "
              "have been done. Connect again; repeat it if that is safe."},
    KindClass{ErrorKind::kInternal, "InternalError",
              "A failure inside the server that is no fault of the call: it will fail again."},
};

PyObject* g_base = nullptr;
std::array<PyObject*, kKindClasses.size()> g_classes{};

PyObject* class_of(ErrorKind kind) {
  for (std::size_t i = 0; i < kKindClasses.size(); ++i)
    if (kKindClasses[i].kind == kind) return g_classes[i];
  return g_base;
}

}  // namespace

void bind_errors(py::module_& m) {
  g_base = PyErr_NewExceptionWithDoc(
      "flocke.Error",
      "Every Flocke failure. `kind` names it (\"not found\", ...); the subclass says the same "
      "as a type, so `except flocke.NotFound` catches one cause.",
      PyExc_RuntimeError, nullptr);
  m.attr("Error") = py::handle(g_base);
  for (std::size_t i = 0; i < kKindClasses.size(); ++i) {
    // Not std::string's operator+, where GCC 12's -Wrestrict misfires.
    char qualified[64];
    std::snprintf(qualified, sizeof qualified, "flocke.%s", kKindClasses[i].name);
    g_classes[i] = PyErr_NewExceptionWithDoc(qualified, kKindClasses[i].doc, g_base, nullptr);
    py::handle(g_classes[i]).attr("kind") =
        py::str(std::string(error_kind_name(kKindClasses[i].kind)));
    m.attr(kKindClasses[i].name) = py::handle(g_classes[i]);
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(class_of(e.kind()), e.what());
    }
  });
}

}  // namespace flocke::python
