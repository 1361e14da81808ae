// The JSON face of the wire messages, for the HTTP API: protobuf's canonical JSON mapping
// with the proto field names and every field printed (int64 as strings, NaN as "NaN"),
// and the one table from an error kind to an HTTP status.
#pragma once

#include <google/protobuf/message.h>

#include <string>

#include "proto/api.pb.h"
#include "proto/error.h"

namespace flocke::server {

std::string to_json(const google::protobuf::Message& message);
// The set member of a Response's `kind`, as JSON ("{}" for none).
std::string response_json(const proto::Response& response);
// Error(kInvalidArgument) naming what JSON could not be read, for a person to act on.
void parse_json(const std::string& json, google::protobuf::Message& into);

int http_status_of(ErrorKind kind);
// {"error": {"kind": "not_found", "message": "..."}}
std::string error_json(ErrorKind kind, const std::string& message);

}  // namespace flocke::server
