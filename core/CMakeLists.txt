# The brain: pure C++ and Eigen, no I/O. Links only the proto layer (BrainState).
add_library(flocke_core STATIC
  ablation.cpp avoidance_microzone.cpp body_conventions.cpp brain.cpp brain_diff.cpp
  brain_state.cpp cerebellum.cpp competence_gate.cpp config_check.cpp freenove_cpg.cpp freenove_ik.cpp
  inferior_olive.cpp mogli_cpg.cpp motor_decoder.cpp neuromodulators.cpp obstacle_reflex.cpp
  posture_reflexes.cpp random.cpp reward.cpp reward_modulated_stdp.cpp run_and_tumble.cpp
  sensor_encoder.cpp sensor_guard.cpp spiking_network.cpp spinal_cpg.cpp steering.cpp synthetic_body.cpp
  step_figures.cpp task_error.cpp telemetry_frame.cpp topology.cpp)
flocke_link_folder(core)
target_include_directories(flocke_core PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_core PUBLIC Eigen3::Eigen flocke_proto)
target_compile_definitions(flocke_core PUBLIC EIGEN_NO_DEBUG)
# -fno-trapping-math lets GCC if-convert float comparisons in the neuron and synapse
# loops, so they vectorise; results are unchanged (this is not -ffast-math), we never read
# FP exceptions. -ffp-contract=off keeps a*b+c two roundings on every target, so a brain
# computes the same on an x86 server, a native build and the Pi's FMA-capable aarch64.
target_compile_options(flocke_core PRIVATE -fno-trapping-math -ffp-contract=off)
