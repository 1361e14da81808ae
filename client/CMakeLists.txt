# Robot-side code. lib/ is libflocke-client (brain files, telemetry files; later connect,
# auth, brain sync, the telemetry spool); each program has its own folder. Programs land
# in build/bin/.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# The bit-exact replay of a session (and the brain it starts from): the CLI's `session
# replay` and the server's (the dashboard's Replay button) share it.
add_library(flocke_session_replay STATIC lib/session_brain.cpp lib/session_replay.cpp)
target_include_directories(flocke_session_replay PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_session_replay PUBLIC flocke_proto flocke_core flocke_bodies
  PRIVATE nlohmann_json::nlohmann_json)
# The one environment of files, locks and the clock (lib/env.h): the client's, and the
# server's for its admin.token.
add_library(flocke_env STATIC lib/env.cpp)
target_include_directories(flocke_env PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_env PUBLIC flocke_proto)
add_library(flocke_client STATIC lib/brain_file.cpp lib/frame_file.cpp lib/registry.cpp
  lib/server_connection.cpp
  lib/session_spool.cpp lib/session_stream.cpp)
flocke_link_folder(client)
target_include_directories(flocke_client PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_client PUBLIC flocke_proto flocke_env flocke_core flocke_bodies flocke_session_replay
  PRIVATE Boost::headers OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json)

# flocke_hardware: the Pi's devices (PCA9685, MPU6050 over i2c-dev; HC-SR04 over libgpiod).
find_package(PkgConfig REQUIRED)
# libgpiod 1.x (Debian 12, Raspberry Pi OS Bookworm); 2.x changed the whole API.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod<2)
add_library(flocke_hardware STATIC hardware/linux_i2c_bus.cpp hardware/pca9685.cpp
  hardware/mpu6050.cpp hardware/imu_fusion.cpp hardware/hcsr04.cpp hardware/gpiod_sonar_pins.cpp
  hardware/freenove_servos.cpp)
target_include_directories(flocke_hardware PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_hardware PUBLIC flocke_core PRIVATE flocke_proto PkgConfig::GPIOD
  Threads::Threads)

# flocke_robot: the robot's session (control loop, backends' interface, online and offline
# sessions), without MuJoCo; flocke_robot_sim adds the MuJoCo backend where it is built.
add_library(flocke_robot STATIC robot/control_loop.cpp robot/robot_session.cpp
  robot/stop_signals.cpp robot/hardware_backend.cpp robot/ab_experiment.cpp
  robot/session_length.cpp)
target_link_libraries(flocke_robot PUBLIC flocke_client flocke_hardware
  nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
add_executable(flocke-robot flocke-robot/main.cpp)
target_link_libraries(flocke-robot PRIVATE flocke_robot CLI11::CLI11 fmt::fmt)
if(FLOCKE_WITH_MUJOCO)
  add_library(flocke_robot_sim STATIC flocke-robot/sim_backend.cpp)
  target_link_libraries(flocke_robot_sim PUBLIC flocke_robot flocke_models)
  target_compile_definitions(flocke_robot_sim PUBLIC FLOCKE_HAVE_MUJOCO)
  target_link_libraries(flocke-robot PRIVATE flocke_robot_sim)
endif()
set_target_properties(flocke-robot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# flocke-demo: a brain on the synthetic body (no simulator).
add_executable(flocke-demo flocke-demo/flocke_demo.cpp)
target_link_libraries(flocke-demo PRIVATE flocke_client flocke_core CLI11::CLI11 fmt::fmt)

# flocke-train: simulation training (needs MuJoCo, so never part of the Pi build).
if(FLOCKE_WITH_MUJOCO)
add_executable(flocke-train flocke-train/flocke_train.cpp)
target_link_libraries(flocke-train PRIVATE flocke_client flocke_models CLI11::CLI11 fmt::fmt
                                           nlohmann_json::nlohmann_json)

set_target_properties(flocke-train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
set_target_properties(flocke-demo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# flocke: the command line (CLI11), over libflocke-client.
add_executable(flocke flocke/main.cpp flocke/cli_context.cpp flocke/brain_commands.cpp
  flocke/session_commands.cpp flocke/job_commands.cpp flocke/account_commands.cpp)
target_compile_definitions(flocke PRIVATE FLOCKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(flocke PRIVATE flocke_client CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json)
if(FLOCKE_WITH_MUJOCO)
  target_sources(flocke PRIVATE flocke/ab_command.cpp)
  target_link_libraries(flocke PRIVATE flocke_robot_sim)
endif()
set_target_properties(flocke PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
