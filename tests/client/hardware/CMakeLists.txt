# Tests of the Pi's hardware layer (client/hardware, the hardware backend) against
# register-level models of the PCA9685, the MPU6050 and the HC-SR04 (device_models.h).
# Label: client. No MuJoCo and no server: these also run in the aarch64 build under qemu.
add_executable(flocke-hardware-tests pca9685_test.cpp mpu6050_test.cpp hcsr04_test.cpp
  hardware_backend_test.cpp)
target_link_libraries(flocke-hardware-tests PRIVATE flocke_robot flocke_hardware
  GTest::gtest_main)
gtest_discover_tests(flocke-hardware-tests PROPERTIES LABELS client DISCOVERY_TIMEOUT 60)

# A dry run of a 10-second walk prints servo angles within the kit's limits (under qemu in
# the aarch64 build: the emulator, empty natively, runs the program).
add_test(NAME client.dry_run_walk
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dry_run_walk_test.sh $<TARGET_FILE:flocke-robot>
          ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(client.dry_run_walk PROPERTIES LABELS client TIMEOUT 120)
