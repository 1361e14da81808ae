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
  connection.cpp connection_limits.cpp event_sink.cpp frame_ingest.cpp
  job_runner.cpp job_spec.cpp log_text.cpp login_throttle.cpp memory_trim.cpp metrics.cpp
  request_dispatcher.cpp handlers/access.cpp handlers/brains.cpp handlers/jobs.cpp
  handlers/principals.cpp handlers/server_status.cpp handlers/sessions.cpp handlers/versions.cpp
  fleet_presence.cpp replay_verdict.cpp session_series.cpp
  http/api_routes.cpp http/http_server.cpp http/http_threads.cpp http/json_wire.cpp
  http/live_socket.cpp
  http/web_sessions.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cpp
  server.cpp server_config.cpp server_context.cpp watch_hub.cpp wire_convert.cpp write_queue.cpp)
# The dashboard, compiled in: server/web/ and Debian's Chart.js (libjs-chart.js).
set(FLOCKE_CHART_JS /usr/share/javascript/chart.js/chart.min.js)
if(NOT EXISTS ${FLOCKE_CHART_JS})
  message(FATAL_ERROR "${FLOCKE_CHART_JS} is missing: apt-get install libjs-chart.js "
                      "(deploy/install-deps.sh does)")
endif()
file(GLOB FLOCKE_WEB_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*.js
     ${CMAKE_CURRENT_SOURCE_DIR}/web/*.css ${CMAKE_CURRENT_SOURCE_DIR}/web/*.html)
set(web_entries "/assets/chart.min.js=${FLOCKE_CHART_JS}")
foreach(f IN LISTS FLOCKE_WEB_FILES)
  get_filename_component(name ${f} NAME)
  if(name STREQUAL "index.html")
    list(APPEND web_entries "/=${f}")
  else()
    list(APPEND web_entries "/assets/${name}=${f}")
  endif()
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/web_assets.list "${web_entries}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cpp
          -DLIST_FILE=${CMAKE_CURRENT_BINARY_DIR}/web_assets.list -P ${CMAKE_CURRENT_SOURCE_DIR}/http/embed_web_assets.cmake
  DEPENDS ${FLOCKE_WEB_FILES} ${FLOCKE_CHART_JS} ${CMAKE_CURRENT_SOURCE_DIR}/http/embed_web_assets.cmake
          ${CMAKE_CURRENT_BINARY_DIR}/web_assets.list
  COMMENT "Embedding the dashboard (server/web) in flocke-server")
target_include_directories(flocke_server PUBLIC ${FLOCKE_INCLUDE_DIR})
target_compile_definitions(flocke_server PUBLIC FLOCKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(flocke_server PUBLIC flocke_proto flocke_core flocke_models flocke_storage
  flocke_session_replay flocke_env
  Boost::headers OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog fmt::fmt
  PRIVATE nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)

add_executable(flocke-server flocke-server/main.cpp)
target_link_libraries(flocke-server PRIVATE flocke_server CLI11::CLI11)
set_target_properties(flocke-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
