# Bodies and worlds: the MJCF files (bodies/, scenes/) and the MuJoCo 2.2.2 binding.
# flocke_bodies (the body table and per-body brain defaults) needs no MuJoCo, so the Pi's
# flocke-robot links it alone; flocke_models is the simulator part.
add_library(flocke_bodies STATIC body_description.cpp brain_defaults.cpp)
flocke_link_folder(models)
target_include_directories(flocke_bodies PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_bodies PUBLIC flocke_core)
if(NOT FLOCKE_WITH_MUJOCO)
  return()
endif()

find_package(mujoco REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
add_library(flocke_models STATIC world.cpp mujoco_body.cpp hills_terrain.cpp drift_profile.cpp training.cpp
  gait_analysis.cpp)
target_include_directories(flocke_models PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_models PUBLIC flocke_bodies mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json PkgConfig::FFTW3)
target_compile_definitions(flocke_models PRIVATE FLOCKE_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
