# Robot-side code: brain files, and for now flocke-demo (a brain on a synthetic body).
add_library(flocke_client STATIC brain_file.cpp frame_file.cpp)
target_include_directories(flocke_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_client PUBLIC flocke_proto flocke_core)

add_executable(flocke-demo flocke_demo.cpp)
target_link_libraries(flocke-demo PRIVATE flocke_client flocke_core CLI11::CLI11 fmt::fmt)

find_package(nlohmann_json REQUIRED)
# flocke-train: simulation training (needs MuJoCo, so never part of the Pi build).
add_executable(flocke-train flocke_train.cpp)
target_link_libraries(flocke-train PRIVATE flocke_client flocke_models CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
