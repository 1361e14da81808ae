# Tests of flocke-server (label server), each against a real server process on a free
# 127.0.0.1 port (server_process.h): hostile input, roles and tokens, TLS, push
# conflicts, training jobs, reading a session's frames, clients turned against the server.
find_package(nlohmann_json REQUIRED)
add_executable(flocke-server-tests bad_input_test.cpp conflict_test.cpp hostile_clients_test.cpp
  http_api_test.cpp
  job_test.cpp read_frames_test.cpp security_test.cpp viewers_test.cpp)
target_link_libraries(flocke-server-tests PRIVATE flocke_client flocke_core
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(flocke-server-tests PRIVATE
  FLOCKE_SERVER_BINARY="$<TARGET_FILE:flocke-server>" FLOCKE_CLI_BINARY="$<TARGET_FILE:flocke>"
  FLOCKE_ROBOT_BINARY="$<TARGET_FILE:flocke-robot>")
add_dependencies(flocke-server-tests flocke-server flocke flocke-robot)
gtest_discover_tests(flocke-server-tests PROPERTIES LABELS server DISCOVERY_TIMEOUT 60)

# The server's parts on their own (no process): log escaping, the login throttle, the
# connection caps, the write queue.
add_executable(flocke-server-parts-tests server_parts_test.cpp)
target_link_libraries(flocke-server-parts-tests PRIVATE flocke_server GTest::gtest_main)
gtest_discover_tests(flocke-server-parts-tests PROPERTIES LABELS server)
