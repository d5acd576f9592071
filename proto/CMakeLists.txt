# uavcr::proto: generated messages and gRPC stubs of proto/uavcr/v1.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

set(UAVCR_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/uavcr/v1/traffic.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/uavcr/v1/model.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/uavcr/v1/scenario.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/uavcr/v1/advisory_service.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/uavcr/v1/admin_service.proto
  # Client side of the standard health service (the server uses gRPC's built-in one).
  ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/health.proto)
set(UAVCR_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${UAVCR_PROTO_OUT})

get_target_property(UAVCR_GRPC_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
set(UAVCR_PROTO_SRCS)
foreach(proto ${UAVCR_PROTOS})
  get_filename_component(stem ${proto} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  get_filename_component(rel_dir ${rel} DIRECTORY)
  set(base ${UAVCR_PROTO_OUT}/${rel_dir}/${stem})
  set(outs ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${UAVCR_PROTO_OUT}
      --grpc_out=${UAVCR_PROTO_OUT}
      --plugin=protoc-gen-grpc=${UAVCR_GRPC_PLUGIN}
      ${proto}
    DEPENDS ${proto} protobuf::protoc
    COMMENT "protoc ${stem}.proto"
    VERBATIM)
  list(APPEND UAVCR_PROTO_SRCS ${base}.pb.cc ${base}.grpc.pb.cc)
endforeach()

add_library(uavcr_proto STATIC ${UAVCR_PROTO_SRCS})
add_library(uavcr::proto ALIAS uavcr_proto)
target_include_directories(uavcr_proto SYSTEM PUBLIC ${UAVCR_PROTO_OUT})
target_compile_features(uavcr_proto PUBLIC cxx_std_20)
target_link_libraries(uavcr_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
