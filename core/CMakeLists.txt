# The brain: pure C++ and Eigen, no I/O. Links only the proto layer (BrainState).
file(GLOB FLOCKE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(flocke_core STATIC ${FLOCKE_CORE_SOURCES})
target_include_directories(flocke_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_core PUBLIC Eigen3::Eigen flocke_proto)
target_compile_definitions(flocke_core PUBLIC EIGEN_NO_DEBUG)
# -fno-trapping-math lets GCC if-convert float comparisons in the neuron and synapse
# loops, so they vectorise; results are unchanged (this is not -ffast-math), we never read
# FP exceptions. -ffp-contract=off keeps a*b+c two roundings on every target, so a brain
# computes the same on an x86 server, a native build and the Pi's FMA-capable aarch64.
target_compile_options(flocke_core PRIVATE -fno-trapping-math -ffp-contract=off)
