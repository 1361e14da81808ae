// JSON through protobuf's own mapping: nothing to keep in step with api.proto by hand.
#include "server/http/json_wire.h"

#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>

namespace flocke::server {

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) throw Error(ErrorKind::kIo, "cannot write JSON: " + status.ToString());
  return out;
}

std::string response_json(const proto::Response& response) {
  const auto* oneof = response.GetDescriptor()->FindOneofByName("kind");
  const auto* field = response.GetReflection()->GetOneofFieldDescriptor(response, oneof);
  if (field == nullptr) return "{}";
  return to_json(response.GetReflection()->GetMessage(response, field));
}

void parse_json(const std::string& json, google::protobuf::Message& into) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status =
      google::protobuf::util::JsonStringToMessage(json.empty() ? "{}" : json, &into, options);
  if (!status.ok()) {
    throw Error(ErrorKind::kInvalidArgument, "the body is not a JSON " +
                                                 into.GetDescriptor()->name() + ": " +
                                                 std::string(status.message()));
  }
}

int http_status_of(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInvalidArgument: return 400;
    case ErrorKind::kUnauthenticated: return 401;
    case ErrorKind::kPermissionDenied: return 403;
    case ErrorKind::kNotFound: return 404;
    case ErrorKind::kConflict: return 409;
    case ErrorKind::kTooLarge: return 413;
    case ErrorKind::kUnavailable:
    case ErrorKind::kLinkLost: return 503;
    case ErrorKind::kProtocol: return 400;
    case ErrorKind::kSchema:
    case ErrorKind::kCorrupt:
    case ErrorKind::kIo:
    case ErrorKind::kInternal: return 500;
  }
  return 500;
}

std::string error_json(ErrorKind kind, const std::string& message) {
  std::string name(error_kind_name(kind));
  for (char& c : name)
    if (c == ' ') c = '_';
  return nlohmann::json{{"error", {{"kind", name}, {"message", message}}}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace flocke::server
