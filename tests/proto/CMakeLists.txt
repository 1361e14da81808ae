# Tests of the wire library (proto/): framing and the error vocabulary. Label: proto.
add_executable(flocke-proto-tests framing_test.cpp)
target_link_libraries(flocke-proto-tests PRIVATE flocke_proto GTest::gtest_main)
gtest_discover_tests(flocke-proto-tests PROPERTIES LABELS proto DISCOVERY_TIMEOUT 60)
