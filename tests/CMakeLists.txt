# Test suites by layer (ctest -L core|models|storage|server|client|integration) and the
# benchmark binary flocke-bench.
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(client)
add_subdirectory(models)
add_subdirectory(storage)
add_subdirectory(integration)
add_subdirectory(server)
add_subdirectory(fuzz)
add_subdirectory(load)
add_subdirectory(bench)
