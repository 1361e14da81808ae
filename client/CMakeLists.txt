# Robot-side code. lib/ is libflocke-client (brain files, telemetry files; later connect,
# auth, brain sync, the telemetry spool); each program has its own folder. Programs land
# in build/bin/.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
add_library(flocke_client STATIC lib/brain_file.cpp lib/frame_file.cpp lib/server_connection.cpp
  lib/session_stream.cpp)
flocke_link_folder(client)
target_include_directories(flocke_client PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_client PUBLIC flocke_proto flocke_core
  PRIVATE Boost::headers OpenSSL::SSL OpenSSL::Crypto)

# flocke-demo: a brain on the synthetic body (no simulator).
add_executable(flocke-demo flocke-demo/flocke_demo.cpp)
target_link_libraries(flocke-demo PRIVATE flocke_client flocke_core CLI11::CLI11 fmt::fmt)

find_package(nlohmann_json REQUIRED)
# flocke-train: simulation training (needs MuJoCo, so never part of the Pi build).
add_executable(flocke-train flocke-train/flocke_train.cpp)
target_link_libraries(flocke-train PRIVATE flocke_client flocke_models CLI11::CLI11 fmt::fmt
                                           nlohmann_json::nlohmann_json)

set_target_properties(flocke-demo flocke-train PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# flocke: the command line (CLI11), over libflocke-client.
add_executable(flocke flocke/main.cpp flocke/cli_context.cpp flocke/brain_commands.cpp
  flocke/session_commands.cpp flocke/job_commands.cpp flocke/account_commands.cpp)
target_compile_definitions(flocke PRIVATE FLOCKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(flocke PRIVATE flocke_client CLI11::CLI11 fmt::fmt)
set_target_properties(flocke PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
