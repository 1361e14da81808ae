# Unit tests of the brain (core/). Label: core.
add_executable(flocke-core-tests
  ablation_test.cpp avoidance_microzone_test.cpp body_conventions_test.cpp brain_diff_test.cpp
  brain_test.cpp step_figures_test.cpp telemetry_frame_test.cpp cerebellum_test.cpp competence_gate_test.cpp config_check_test.cpp freenove_cpg_test.cpp
  freenove_ik_test.cpp inferior_olive_test.cpp mogli_cpg_test.cpp motor_decoder_test.cpp
  neuromodulators_test.cpp obstacle_reflex_test.cpp posture_reflexes_test.cpp random_test.cpp
  reward_modulated_stdp_test.cpp reward_test.cpp run_and_tumble_test.cpp sensor_encoder_test.cpp
  sensor_guard_test.cpp
  spiking_network_test.cpp spinal_cpg_test.cpp steering_test.cpp task_error_test.cpp
  topology_test.cpp)
target_link_libraries(flocke-core-tests PRIVATE flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-core-tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# Brain::step allocates nothing: its own binary, since it replaces global operator new.
add_executable(flocke-step-allocation-check step_allocation_check.cpp)
target_link_libraries(flocke-step-allocation-check PRIVATE flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-step-allocation-check PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# The brain's motor commands on the synthetic body as exact hex floats, for comparing
# builds (x86-64 against aarch64 under qemu: deploy/check-aarch64-commands.sh); not a test.
add_executable(flocke-command-trace command_trace.cpp)
target_link_libraries(flocke-command-trace PRIVATE flocke_client flocke_core CLI11::CLI11)
