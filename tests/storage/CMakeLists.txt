# Tests of the brain registry (storage/) on real SQLite files. Label: storage.
# flocke-storage-tests use the public headers only; flocke-storage-internal-tests test the
# internals (the manifest codec) and add the source root to reach storage/internal/.
find_package(SQLite3 REQUIRED)
add_executable(flocke-storage-tests
  accounts_test.cpp brain_registry_test.cpp compare_and_swap_test.cpp corruption_test.cpp
  crash_safety_test.cpp dedup_test.cpp job_queue_test.cpp retention_test.cpp session_log_test.cpp
  power_loss_test.cpp power_loss_vfs.cpp push_validation_test.cpp threads_test.cpp
  upgrade_test.cpp)
target_compile_definitions(flocke-storage-tests PRIVATE
  FLOCKE_STORAGE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(flocke-storage-tests PRIVATE flocke_storage flocke_core SQLite::SQLite3
                                                   GTest::gtest_main)
gtest_discover_tests(flocke-storage-tests PROPERTIES LABELS storage DISCOVERY_TIMEOUT 60)

add_executable(flocke-storage-internal-tests manifest_test.cpp)
target_include_directories(flocke-storage-internal-tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke-storage-internal-tests PRIVATE flocke_storage GTest::gtest_main)
gtest_discover_tests(flocke-storage-internal-tests PROPERTIES LABELS storage DISCOVERY_TIMEOUT 60)
