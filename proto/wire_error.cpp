// ErrorKind <-> ErrorCode.
#include "proto/wire_error.h"

namespace flocke {

proto::ErrorCode wire_error_code(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInvalidArgument: return proto::INVALID_ARGUMENT;
    case ErrorKind::kNotFound: return proto::NOT_FOUND;
    case ErrorKind::kConflict: return proto::CONFLICT;
    case ErrorKind::kCorrupt: return proto::CORRUPT;
    case ErrorKind::kTooLarge: return proto::TOO_LARGE;
    case ErrorKind::kSchema: return proto::SCHEMA;
    case ErrorKind::kIo: return proto::IO;
    case ErrorKind::kUnavailable: return proto::UNAVAILABLE;
    case ErrorKind::kUnauthenticated: return proto::UNAUTHENTICATED;
    case ErrorKind::kPermissionDenied: return proto::PERMISSION_DENIED;
    case ErrorKind::kProtocol: return proto::PROTOCOL;
    case ErrorKind::kInternal: return proto::INTERNAL;
    case ErrorKind::kLinkLost: return proto::UNAVAILABLE;  // a client's own; never sent
  }
  return proto::INTERNAL;
}

ErrorKind error_kind_of(proto::ErrorCode code) {
  switch (code) {
    case proto::INVALID_ARGUMENT: return ErrorKind::kInvalidArgument;
    case proto::NOT_FOUND: return ErrorKind::kNotFound;
    case proto::CONFLICT: return ErrorKind::kConflict;
    case proto::CORRUPT: return ErrorKind::kCorrupt;
    case proto::TOO_LARGE: return ErrorKind::kTooLarge;
    case proto::SCHEMA: return ErrorKind::kSchema;
    case proto::UNAVAILABLE: return ErrorKind::kUnavailable;
    case proto::UNAUTHENTICATED: return ErrorKind::kUnauthenticated;
    case proto::PERMISSION_DENIED: return ErrorKind::kPermissionDenied;
    case proto::PROTOCOL: return ErrorKind::kProtocol;
    case proto::IO: return ErrorKind::kIo;
    default: return ErrorKind::kInternal;  // INTERNAL, or a code of a newer server
  }
}

}  // namespace flocke
