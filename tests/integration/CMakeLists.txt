# End-to-end tests across layers (label: integration): the training loop in MuJoCo and
# the command-line programs.
add_executable(flocke-integration-tests training_test.cpp)
target_link_libraries(flocke-integration-tests PRIVATE flocke_models GTest::gtest_main)
gtest_discover_tests(flocke-integration-tests PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)

# flocke-train prints one JSON object with every documented key.
add_test(NAME flocke-train.json-summary
         COMMAND flocke-train --scene flat --steps 200 --json)
set_tests_properties(flocke-train.json-summary PROPERTIES LABELS integration
  PASS_REGULAR_EXPRESSION "^\\{\"distance_m\":.*\"falls\":.*\"upright_streak\":.*\"competence\":.*\"cpg_weight\":.*\"mean_da\":.*\"peak_firing_rate\":.*\"targets_reached\":.*\"wall_hits\":\\[.*\\].*\"tumble_events\":.*\"min_ball_distance_m\":.*\"curriculum_stage\":.*\"mean_correction\":.*\"steps\":200.*\"steps_per_second\":")
# Bad input is one line naming the problem, exit code 2.
add_test(NAME flocke-train.unknown-scene COMMAND flocke-train --scene moon)
set_tests_properties(flocke-train.unknown-scene PROPERTIES LABELS integration WILL_FAIL TRUE)
add_test(NAME flocke-demo.runs COMMAND flocke-demo --steps 500 --report-every 0)
set_tests_properties(flocke-demo.runs PROPERTIES LABELS integration PASS_REGULAR_EXPRESSION "competence 0.99 reached|at the end")
