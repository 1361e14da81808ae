// Errors of the brain registry: a flocke::Error (proto/error.h) whose message names the
// brain, version, ref, session or file concerned. StorageErrorKind is the shared
// ErrorKind, so the server maps registry failures like any other.
#pragma once

#include <string>

#include "proto/error.h"

namespace flocke::storage {

using StorageErrorKind = ErrorKind;

class StorageError : public Error {
 public:
  StorageError(StorageErrorKind kind, const std::string& message) : Error(kind, message) {}
};

}  // namespace flocke::storage
