# Tests of the wire library (proto/): framing and the error vocabulary. Label: proto.
add_executable(flocke-proto-tests framing_test.cpp wire_error_test.cpp)
target_link_libraries(flocke-proto-tests PRIVATE flocke_proto GTest::gtest_main)
gtest_discover_tests(flocke-proto-tests PROPERTIES LABELS proto DISCOVERY_TIMEOUT 60)

if(NOT FLOCKE_WITH_MUJOCO)
  return()  # the rest needs flocke-server
endif()

# The wire spoken from Python (proto/README.md "The wire protocol"): python_client.py
# against a real flocke-server on a fresh data folder, with modules protoc makes at test
# time. Needs python3-protobuf (deploy/install-deps.sh). Building flocke-proto-tests also
# builds the server, so `ctest -L proto` has what it runs.
add_test(NAME proto.python_client
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_python_client.sh $<TARGET_FILE:flocke-server>
                 ${Protobuf_PROTOC_EXECUTABLE} ${PROJECT_SOURCE_DIR})
set_tests_properties(proto.python_client PROPERTIES LABELS "proto;integration" TIMEOUT 120)
add_dependencies(flocke-proto-tests flocke-server)
