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

# The README's main command (deploy/ab-demo.sh) on a fresh data folder, reduced.
add_test(NAME integration.readme_main_command
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ab_demo_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(integration.readme_main_command PROPERTIES LABELS integration TIMEOUT 300)

# The robot's build without MuJoCo (what the Pi builds): proto, core, the body table and
# client/ must configure and build with FLOCKE_WITH_MUJOCO=OFF.
add_test(NAME integration.robot_builds_without_mujoco
  COMMAND sh -c "rm -rf \"$0\" && cmake -S \"$1\" -B \"$0\" -DFLOCKE_WITH_MUJOCO=OFF >/dev/null && cmake --build \"$0\" -j2 --target flocke-robot flocke >/dev/null && \"$0/bin/flocke-robot\" --help >/dev/null"
    ${PROJECT_BINARY_DIR}/robot-without-mujoco ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.robot_builds_without_mujoco PROPERTIES LABELS integration
  TIMEOUT 1200)

# deploy/install-pi.sh and install-server.sh into staging roots: files, modes (token 0600),
# idempotence, the installed configs parse and run a real session, systemd-analyze verify.
add_test(NAME integration.deploy_install
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy_install_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(integration.deploy_install PROPERTIES LABELS integration TIMEOUT 120)
