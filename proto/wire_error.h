// The one switch between the error vocabulary (proto/error.h) and the wire's ErrorCode
// (api.proto), used by the server to answer and by the client to rethrow.
#pragma once

#include "proto/api.pb.h"
#include "proto/error.h"

namespace flocke {

proto::ErrorCode wire_error_code(ErrorKind kind);
// INTERNAL and unknown codes come back as kIo: something failed on the server's side.
ErrorKind error_kind_of(proto::ErrorCode code);

}  // namespace flocke
