# Bodies and worlds: the MJCF files (bodies/, scenes/) and the MuJoCo 2.2.2 binding.
find_package(mujoco REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
add_library(flocke_models STATIC world.cpp body_description.cpp mujoco_body.cpp drift_profile.cpp training.cpp
  gait_analysis.cpp brain_defaults.cpp)
flocke_link_folder(models)
target_include_directories(flocke_models PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_models PUBLIC flocke_core mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json PkgConfig::FFTW3)
target_compile_definitions(flocke_models PRIVATE FLOCKE_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
