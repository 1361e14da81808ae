# Test suites by layer (ctest -L core|models|storage|server|client|python|integration) and the
# benchmark binary flocke-bench. Without MuJoCo (FLOCKE_WITH_MUJOCO=OFF, the Pi's and the
# aarch64 cross build's configuration) only proto/, core/ and client/ are here, each with
# the tests that need neither MuJoCo nor the server, and Google Benchmark is not needed.
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(client)
if(NOT FLOCKE_WITH_MUJOCO)
  return()
endif()

find_package(benchmark REQUIRED)
add_subdirectory(models)
add_subdirectory(storage)
add_subdirectory(integration)
add_subdirectory(server)
add_subdirectory(web)
add_subdirectory(fuzz)
add_subdirectory(load)
if(FLOCKE_WITH_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(bench)
