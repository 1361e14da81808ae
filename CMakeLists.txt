# Flocke: brain-persistence service for spiking-neural-network quadrupeds.
cmake_minimum_required(VERSION 3.25)
project(flocke VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLOCKE_NATIVE "Tune for this machine's CPU (-march=native); off for portable builds" OFF)
# Off: the robot's build (the Pi): proto, core, the body table and client/ (flocke-robot
# with its hardware backend, the flocke CLI), without MuJoCo, SQLite or the server.
option(FLOCKE_WITH_MUJOCO "Build the simulator parts, storage, the server and their tests" ON)
# On by default with MuJoCo. Without it (default off there) it builds the tests that need
# neither MuJoCo nor the server: proto's framing, core's, client's unit tests and
# flocke-command-trace; the aarch64 build runs them under qemu (deploy/build-aarch64.sh).
option(FLOCKE_BUILD_TESTS "Build the test suites and benchmarks" ${FLOCKE_WITH_MUJOCO})
# `import flocke` (python/): on where the server is built; off on the Pi's build.
option(FLOCKE_WITH_PYTHON "Build the Python module (pybind11)" ${FLOCKE_WITH_MUJOCO})

add_compile_options(-Wall -Wextra)
# The Python module is a shared object, and it links the static libraries.
if(FLOCKE_WITH_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(FLOCKE_NATIVE)
  add_compile_options(-march=native)
endif()

# Every dependency comes from a Debian package (deploy/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

enable_testing()

# Each library exports its public headers only, as LevelDB exports include/ and nothing
# else: code includes "core/brain.h" or "storage/brain_registry.h" through build/include,
# a folder of links made here. core/, models/ and client/ are linked whole; proto/ and
# storage/ header by header, so storage/internal/ stays private to storage/ (its own
# sources and the tests of internals add the source root themselves).
set(FLOCKE_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${FLOCKE_INCLUDE_DIR})
function(flocke_link_folder folder)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${FLOCKE_INCLUDE_DIR}/${folder} SYMBOLIC)
endfunction()
function(flocke_link_headers folder)
  file(MAKE_DIRECTORY ${FLOCKE_INCLUDE_DIR}/${folder})
  foreach(header IN LISTS ARGN)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder}/${header}
         ${FLOCKE_INCLUDE_DIR}/${folder}/${header} SYMBOLIC)
  endforeach()
endfunction()

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(client)
if(FLOCKE_WITH_MUJOCO)
  add_subdirectory(storage)
  add_subdirectory(server)
endif()
if(FLOCKE_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(FLOCKE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
