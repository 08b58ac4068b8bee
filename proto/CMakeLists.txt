# proto: the versioned wire API (rl.proto.v1). Generated headers are included as
# "proto/landmark.pb.h" (the build folder is on the include path).
set(RL_PROTO_FILES landmark tile map observation review fleet)

set(RL_PROTO_SRCS)
set(RL_PROTO_HDRS)
foreach(name ${RL_PROTO_FILES})
  set(src ${CMAKE_SOURCE_DIR}/proto/${name}.proto)
  set(out_cc ${CMAKE_BINARY_DIR}/proto/${name}.pb.cc)
  set(out_h ${CMAKE_BINARY_DIR}/proto/${name}.pb.h)
  add_custom_command(
    OUTPUT ${out_cc} ${out_h}
    COMMAND protobuf::protoc
            --proto_path=${CMAKE_SOURCE_DIR}
            --cpp_out=${CMAKE_BINARY_DIR}
            ${src}
    DEPENDS ${src} protobuf::protoc
    COMMENT "protoc proto/${name}.proto"
    VERBATIM)
  list(APPEND RL_PROTO_SRCS ${out_cc})
  list(APPEND RL_PROTO_HDRS ${out_h})
endforeach()

add_library(rl_proto ${RL_PROTO_SRCS} ${RL_PROTO_HDRS})
target_include_directories(rl_proto PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(rl_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to fix.
target_compile_options(rl_proto PRIVATE -Wno-unused-parameter -Wno-error)
