# Tests of the robot-side code (client/). Label: client.
add_executable(flocke-client-tests brain_file_test.cpp frame_file_test.cpp)
target_link_libraries(flocke-client-tests PRIVATE flocke_client flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-client-tests PROPERTIES LABELS client DISCOVERY_TIMEOUT 60)
