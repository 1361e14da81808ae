# flocke-server: the network front (Boost.Asio, TLS over OpenSSL), the request handlers
# over storage/, the ingest thread, the job runner (models/, MuJoCo) and the HTTP port
# (Boost.Beast). The library is what the tests and fuzz targets link; the program is main.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
flocke_link_folder(server)
add_library(flocke_server STATIC
  connection.cpp connection_limits.cpp event_sink.cpp frame_ingest.cpp http_endpoint.cpp
  job_runner.cpp job_spec.cpp log_text.cpp login_throttle.cpp memory_trim.cpp metrics.cpp
  request_dispatcher.cpp handlers/access.cpp handlers/brains.cpp handlers/jobs.cpp
  handlers/principals.cpp handlers/server_status.cpp handlers/sessions.cpp handlers/versions.cpp
  server.cpp server_config.cpp server_context.cpp watch_hub.cpp wire_convert.cpp write_queue.cpp)
target_include_directories(flocke_server PUBLIC ${FLOCKE_INCLUDE_DIR})
target_compile_definitions(flocke_server PUBLIC FLOCKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(flocke_server PUBLIC flocke_proto flocke_core flocke_models flocke_storage
  Boost::headers OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog fmt::fmt
  PRIVATE nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)

add_executable(flocke-server flocke-server/main.cpp)
target_link_libraries(flocke-server PRIVATE flocke_server CLI11::CLI11)
set_target_properties(flocke-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
