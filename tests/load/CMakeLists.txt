# flocke-load, the load generator (see README.md): simulated robots streaming frame
# batches into a real flocke-server. run_load.sh starts a fresh server and runs it; the
# ctest below is a short correctness run (nothing lost or doubled), never a timing check.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_executable(flocke-load flocke_load.cpp)
target_link_libraries(flocke-load PRIVATE flocke_proto Boost::headers CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(flocke-load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME flocke-load.short
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_load.sh --server-bin $<TARGET_FILE:flocke-server>
          --load-bin $<TARGET_FILE:flocke-load> -- --robots 20 --seconds 5 --check)
set_tests_properties(flocke-load.short PROPERTIES LABELS server TIMEOUT 180)

# flocke-hostile: the memory hostile patterns make a server hold (run_hostile.sh runs them).
add_executable(flocke-hostile flocke_hostile.cpp)
target_link_libraries(flocke-hostile PRIVATE flocke_proto CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(flocke-hostile PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The hostile patterns and the robot beside silent watchers, small: it runs, nothing timed.
add_test(NAME flocke-hostile.short
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_hostile.sh --short --build ${PROJECT_BINARY_DIR})
set_tests_properties(flocke-hostile.short PROPERTIES LABELS server TIMEOUT 300)
