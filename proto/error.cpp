// Names of the error kinds, as people and logs read them.
#include "proto/error.h"

namespace flocke {

std::string_view error_kind_name(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInvalidArgument: return "invalid argument";
    case ErrorKind::kNotFound: return "not found";
    case ErrorKind::kConflict: return "conflict";
    case ErrorKind::kCorrupt: return "corrupt";
    case ErrorKind::kTooLarge: return "too large";
    case ErrorKind::kSchema: return "schema";
    case ErrorKind::kIo: return "io";
    case ErrorKind::kUnavailable: return "unavailable";
    case ErrorKind::kUnauthenticated: return "unauthenticated";
    case ErrorKind::kPermissionDenied: return "permission denied";
    case ErrorKind::kProtocol: return "protocol";
    case ErrorKind::kLinkLost: return "link lost";
    case ErrorKind::kInternal: return "internal";
  }
  return "?";
}

bool may_succeed_later(ErrorKind kind) {
  return kind == ErrorKind::kUnavailable || kind == ErrorKind::kLinkLost;
}

}  // namespace flocke
