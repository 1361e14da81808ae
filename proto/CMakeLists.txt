# Wire and state schema, and the small library both ends link: the error vocabulary and
# the length-prefixed framing. protoc runs at build time; generated code lands in the
# build tree and is included as "proto/<name>.pb.h".
add_library(flocke_proto STATIC brain_state.proto frame.proto error.cpp framing.cpp)
protobuf_generate(TARGET flocke_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
target_include_directories(flocke_proto PUBLIC ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/brain_state.pb.cc
  ${CMAKE_CURRENT_BINARY_DIR}/frame.pb.cc PROPERTIES COMPILE_OPTIONS -w)
