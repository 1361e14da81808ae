# libFuzzer targets for what a peer controls byte by byte: the record framing, the
# request dispatcher and the session log's appends (see README.md). They need clang and every library built with
# -fsanitize=address,fuzzer-no-link, so they live in a build of their own that
# run_fuzz.sh configures (CC=clang, -DFLOCKE_FUZZ=ON, the sanitizer in CMAKE_CXX_FLAGS);
# the normal GCC build only registers a ctest test that runs that script for 30 s a target.
option(FLOCKE_FUZZ "Build the libFuzzer targets (clang only; see tests/fuzz/run_fuzz.sh)" OFF)

if(FLOCKE_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
    message(WARNING "FLOCKE_FUZZ: CMAKE_CXX_FLAGS lacks -fsanitize=address,fuzzer-no-link, so "
                    "the libraries are not instrumented; configure through tests/fuzz/run_fuzz.sh")
  endif()
  # Only the executables get libFuzzer's main; the libraries carry its coverage hooks.
  add_executable(fuzz_frame_decoder fuzz_frame_decoder.cpp)
  target_link_libraries(fuzz_frame_decoder PRIVATE flocke_proto)
  add_executable(fuzz_request_dispatcher fuzz_request_dispatcher.cpp)
  target_link_libraries(fuzz_request_dispatcher PRIVATE flocke_server)
  add_executable(fuzz_frame_appends fuzz_frame_appends.cpp)
  target_link_libraries(fuzz_frame_appends PRIVATE flocke_storage)
  find_package(nlohmann_json REQUIRED)
  add_executable(fuzz_http_api fuzz_http_api.cpp)
  target_link_libraries(fuzz_http_api PRIVATE flocke_server nlohmann_json::nlohmann_json)
  foreach(target fuzz_frame_decoder fuzz_request_dispatcher fuzz_frame_appends fuzz_http_api)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address)
  endforeach()
  # Writes the seed corpora (corpus/<target>/); an ordinary program.
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE flocke_proto)
elseif(FLOCKE_FUZZ)
  message(WARNING "FLOCKE_FUZZ needs clang (CC=clang CXX=clang++); no fuzz targets defined")
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # The CI runs every ctest test: a clang build of its own inside this build tree, then each
  # target for 30 s. The first clang build of the stack takes several minutes on 2 cores.
  # Exit code 77 (clang or libFuzzer missing) is a skip, not a failure.
  add_test(NAME fuzz.short-run
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh --seconds 30
                   --build-dir ${CMAKE_CURRENT_BINARY_DIR}/clang-build)
  set_tests_properties(fuzz.short-run PROPERTIES LABELS fuzz TIMEOUT 5400 SKIP_RETURN_CODE 77)
endif()
