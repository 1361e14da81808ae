// The shared connection and output of the flocke commands.
#include "client/flocke/cli_context.h"

#include <fmt/core.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <ctime>

namespace flocke::cli {

client::ConnectOptions CliContext::connect_options() const {
  client::ConnectOptions options;
  options.server = server.empty() ? client::default_server() : server;
  options.token = token.empty() ? client::default_token(data_dir) : token;
  if (options.token.empty()) {
    throw Error(ErrorKind::kUnauthenticated,
                "no token: pass --token, set FLOCKE_TOKEN, or run where " + data_dir +
                    "/admin.token is (the local server's admin)");
  }
  options.client_name = "flocke " FLOCKE_VERSION;
  options.request_timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  options.tls = tls;
  options.tls_ca = tls_ca;
  return options;
}

client::Registry& CliContext::registry() {
  if (!registry_) registry_.emplace(client::Registry::connect(connect_options()));
  return *registry_;
}

std::string json_of(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

bool CliContext::print_json(const google::protobuf::Message& message) const {
  if (!json) return false;
  fmt::print("{}\n", json_of(message));
  return true;
}

void print_table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], row[c].size());
  }
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      out += cells[c];
      if (c + 1 < cells.size()) out += std::string(width[c] - cells[c].size() + 2, ' ');
    }
    fmt::print("{}\n", out);
  };
  line(header);
  for (const auto& row : rows) line(row);
}

std::string short_id(const std::string& version_id) {
  return version_id.empty() ? "-" : version_id.substr(0, 12);
}

std::string local_time(std::int64_t unix_ms) {
  if (unix_ms <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  localtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  return text;
}

}  // namespace flocke::cli
