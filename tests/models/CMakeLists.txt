# Tests of the bodies, worlds and MuJoCo binding (models/). Label: models.
add_executable(flocke-models-tests mujoco_body_test.cpp hills_terrain_test.cpp drift_profile_test.cpp
  gait_analysis_test.cpp)
target_link_libraries(flocke-models-tests PRIVATE flocke_models GTest::gtest_main)
target_compile_definitions(flocke-models-tests PRIVATE FLOCKE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(flocke-models-tests PROPERTIES LABELS models DISCOVERY_TIMEOUT 60)
