# Tests of the robot-side code (client/). Label: client; the ones against a real
# flocke-server process are also labelled integration.
find_package(nlohmann_json REQUIRED)
add_executable(flocke-client-tests brain_file_test.cpp frame_file_test.cpp session_replay_test.cpp)
target_link_libraries(flocke-client-tests PRIVATE flocke_client flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-client-tests PROPERTIES LABELS client DISCOVERY_TIMEOUT 60)

# The hardware backend's tests (no MuJoCo, no server): in both configurations.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hardware/CMakeLists.txt)
  add_subdirectory(hardware)
endif()

if(NOT FLOCKE_WITH_MUJOCO)
  return()  # the rest needs flocke-server (and flocke-robot-tests MuJoCo)
endif()

add_executable(flocke-client-server-tests session_stream_test.cpp flocke_cli_test.cpp registry_test.cpp
  session_replay_cli_test.cpp spool_power_loss_test.cpp)
target_include_directories(flocke-client-server-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(flocke-client-server-tests PRIVATE flocke_client flocke_core
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(flocke-client-server-tests PRIVATE
  FLOCKE_SERVER_BINARY="$<TARGET_FILE:flocke-server>" FLOCKE_CLI_BINARY="$<TARGET_FILE:flocke>")
add_dependencies(flocke-client-server-tests flocke-server flocke)
gtest_discover_tests(flocke-client-server-tests PROPERTIES LABELS "client;integration"
  DISCOVERY_TIMEOUT 60)

# flocke-robot's sessions: the robot library and the MuJoCo backend against a real server.
add_executable(flocke-robot-tests robot_session_test.cpp)
target_include_directories(flocke-robot-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(flocke-robot-tests PRIVATE flocke_robot_sim nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(flocke-robot-tests PRIVATE
  FLOCKE_SERVER_BINARY="$<TARGET_FILE:flocke-server>" FLOCKE_CLI_BINARY="$<TARGET_FILE:flocke>"
  FLOCKE_ROBOT_BINARY="$<TARGET_FILE:flocke-robot>")
add_dependencies(flocke-robot-tests flocke-server flocke flocke-robot)
gtest_discover_tests(flocke-robot-tests PROPERTIES LABELS "client;integration"
  DISCOVERY_TIMEOUT 60)
