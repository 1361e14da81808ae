# Tests of the brain registry (storage/) on real SQLite files. Label: storage.
add_executable(flocke-storage-tests
  accounts_test.cpp brain_registry_test.cpp compare_and_swap_test.cpp corruption_test.cpp
  crash_safety_test.cpp dedup_test.cpp job_queue_test.cpp manifest_test.cpp retention_test.cpp
  session_log_test.cpp)
target_link_libraries(flocke-storage-tests PRIVATE flocke_storage flocke_core GTest::gtest_main)
gtest_discover_tests(flocke-storage-tests PROPERTIES LABELS storage DISCOVERY_TIMEOUT 60)
