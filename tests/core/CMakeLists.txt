# Unit tests of the brain (core/). Label: core.
file(GLOB FLOCKE_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(flocke-core-tests ${FLOCKE_CORE_TEST_SOURCES})
target_link_libraries(flocke-core-tests PRIVATE flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-core-tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# Brain::step allocates nothing: its own binary, since it replaces global operator new.
add_executable(flocke-step-allocation-check step_allocation_check.cpp)
target_link_libraries(flocke-step-allocation-check PRIVATE flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-step-allocation-check PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)
