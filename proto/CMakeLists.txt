# Wire and state schema, and the small library both ends link: the error vocabulary and
# the length-prefixed framing. protoc runs at build time; generated code lands in the
# build tree and is included as "proto/<name>.pb.h".
flocke_link_headers(proto error.h framing.h names.h wire_defaults.h wire_error.h)
add_library(flocke_proto STATIC brain_state.proto frame.proto api.proto error.cpp framing.cpp
  wire_error.cpp names.cpp)
# Generated next to the links, so "proto/frame.pb.h" is found where "proto/error.h" is.
protobuf_generate(TARGET flocke_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${FLOCKE_INCLUDE_DIR}/proto)
target_include_directories(flocke_proto PUBLIC ${FLOCKE_INCLUDE_DIR})
target_link_libraries(flocke_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
set_source_files_properties(${FLOCKE_INCLUDE_DIR}/proto/brain_state.pb.cc
  ${FLOCKE_INCLUDE_DIR}/proto/frame.pb.cc ${FLOCKE_INCLUDE_DIR}/proto/api.pb.cc
  PROPERTIES COMPILE_OPTIONS -w)
