# Wire and state schema. protoc runs at build time; generated code lands in the build tree
# and is included as "proto/<name>.pb.h".
file(GLOB FLOCKE_PROTO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.proto)
add_library(flocke_proto STATIC ${FLOCKE_PROTO_FILES})
protobuf_generate(TARGET flocke_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
target_include_directories(flocke_proto PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(flocke_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(flocke_proto PRIVATE -w)
