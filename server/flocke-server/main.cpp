// flocke-server: the brain service. Flags override the --config file; see --help.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include <sys/resource.h>

#include <cstdio>

#include "proto/error.h"
#include "proto/wire_defaults.h"
#include "server/server.h"

namespace {

// Written whole (a rename), so a reader never sees half a line.
void write_ready_file(const std::string& path, const flocke::server::Server& server) {
  const std::string temp = path + ".tmp";
  std::FILE* f = std::fopen(temp.c_str(), "w");
  if (!f || std::fprintf(f, "%u %u\n", server.port(), server.http_port().value_or(0)) < 0 ||
      std::fclose(f) != 0 || std::rename(temp.c_str(), path.c_str()) != 0) {
    throw flocke::Error(flocke::ErrorKind::kIo, "cannot write --ready-file " + path);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flocke::server;
  CLI::App app{
      "flocke-server: keeps brains, their versions, sessions and telemetry; runs "
      "MuJoCo training jobs"};
  std::string config_file, data, listen, http, tls_cert, tls_key, log_level = "info";
  std::string ready_file;
  int workers = -1;
  app.add_option("--config", config_file, "TOML file of settings (flags override it)")
      ->check(CLI::ExistingFile);
  app.add_option("--data", data, "folder of the store and admin.token [./flocke-data]");
  app.add_option(
      "--listen", listen,
      std::string("address of the wire, HOST:PORT [") + flocke::wire::kDefaultServer + "]");
  app.add_option("--http", http,
                 "address of the dashboard, its API, /healthz and /metrics, HOST:PORT or off [" +
                     std::string(flocke::wire::kDefaultHost) + ":" +
                     std::to_string(flocke::server::kDefaultHttpPort) + "]");
  app.add_option("--tls-cert", tls_cert, "PEM certificate chain: the wire is TLS only");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert");
  app.add_option("--workers", workers, "threads running training jobs [1]")
      ->check(CLI::Range(0, 64));
  app.add_option("--ready-file", ready_file,
                 "once listening, write \"PORT HTTP_PORT\" here (for scripts using port 0)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    spdlog::set_level(spdlog::level::from_str(log_level));
    // One descriptor per robot: the soft limit (often 1,024) up to the hard one.
    if (rlimit files{};
        ::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
      files.rlim_cur = files.rlim_max;
      ::setrlimit(RLIMIT_NOFILE, &files);
    }
    ServerConfig config;
    if (!config_file.empty()) apply_config_file(config_file, config);
    if (!data.empty()) config.data_dir = data;
    if (!listen.empty()) config.listen = parse_endpoint(listen);
    if (http == "off")
      config.http.reset();
    else if (!http.empty())
      config.http = parse_endpoint(http);
    if (!tls_cert.empty()) config.tls_cert = tls_cert;
    if (!tls_key.empty()) config.tls_key = tls_key;
    if (workers >= 0) config.workers = workers;
    Server server(config);
    if (!ready_file.empty()) write_ready_file(ready_file, server);
    server.run(true);
    return 0;
  } catch (const flocke::Error& e) {
    std::fprintf(stderr, "flocke-server: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flocke-server: %s\n", e.what());
    return 1;
  }
}
