# Wire and state schema. protoc runs at build time; generated code lands in the build tree
# and is included as "proto/<name>.pb.h".
add_library(flocke_proto STATIC brain_state.proto frame.proto)
protobuf_generate(TARGET flocke_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
target_include_directories(flocke_proto PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(flocke_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(flocke_proto PRIVATE -w)
