# End-to-end tests across layers (label: integration): the training loop in MuJoCo and
# the command-line programs.
find_package(nlohmann_json REQUIRED)
add_executable(flocke-integration-tests training_test.cpp flocke_train_cli_test.cpp)
target_link_libraries(flocke-integration-tests PRIVATE flocke_models flocke_client nlohmann_json::nlohmann_json
                                                       GTest::gtest_main)
# flocke_train_cli_test.cpp runs the real flocke-train binary.
target_compile_definitions(flocke-integration-tests PRIVATE FLOCKE_TRAIN_BINARY="$<TARGET_FILE:flocke-train>"
                                                            FLOCKE_SOURCE_MODELS="${PROJECT_SOURCE_DIR}/models")
add_dependencies(flocke-integration-tests flocke-train)
gtest_discover_tests(flocke-integration-tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)

add_test(NAME flocke-demo.runs COMMAND flocke-demo --steps 500 --report-every 0)
set_tests_properties(flocke-demo.runs PROPERTIES LABELS integration PASS_REGULAR_EXPRESSION "competence 0.99 reached|at the end")
