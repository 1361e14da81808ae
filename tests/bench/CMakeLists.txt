# flocke-bench: Google Benchmark binary. It measures, it never asserts timings.
add_executable(flocke-bench brain_step_bench.cpp)
target_link_libraries(flocke-bench PRIVATE flocke_core benchmark::benchmark)
