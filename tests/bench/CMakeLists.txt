# flocke-bench: Google Benchmark binary. It measures, it never asserts timings.
add_executable(flocke-bench brain_step_bench.cpp)
target_link_libraries(flocke-bench PRIVATE flocke_core benchmark::benchmark)

# flocke-registry-bench: commit and checkout of brain versions (storage/).
add_executable(flocke-registry-bench registry_bench.cpp)
target_link_libraries(flocke-registry-bench PRIVATE flocke_storage flocke_core benchmark::benchmark benchmark::benchmark_main)

# flocke-dedup-bench: store bytes per version over real learning sessions (storage/).
add_executable(flocke-dedup-bench session_dedup_bench.cpp)
target_link_libraries(flocke-dedup-bench PRIVATE flocke_storage flocke_core CLI11::CLI11 fmt::fmt)

# flocke-wire-bench: pull and push of a brain over loopback against a real server.
add_executable(flocke-wire-bench wire_bench.cpp)
target_link_libraries(flocke-wire-bench PRIVATE flocke_server flocke_client CLI11::CLI11 fmt::fmt)

add_executable(flocke-robot-loop-bench robot_loop_bench.cpp)
target_link_libraries(flocke-robot-loop-bench PRIVATE flocke_robot_sim CLI11::CLI11 fmt::fmt)
