# Tests of the brain registry (storage/) on real SQLite files. Label: storage.
file(GLOB FLOCKE_STORAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(flocke-storage-tests ${FLOCKE_STORAGE_TEST_SOURCES})
target_link_libraries(flocke-storage-tests PRIVATE flocke_storage flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-storage-tests PROPERTIES LABELS storage DISCOVERY_TIMEOUT 60)
