# proto/: the API of proto/uavcr/v1 as two targets, so a library that needs messages only
# (io, model, the trainer) builds without gRPC:
#   uavcr::proto_messages  generated messages (protobuf only)
#   uavcr::proto_grpc      generated service stubs (gRPC), only with UAVCR_WITH_GRPC
find_package(Protobuf REQUIRED)

set(UAVCR_MESSAGE_PROTOS
  uavcr/v1/traffic.proto
  uavcr/v1/model.proto
  uavcr/v1/scenario.proto
  uavcr/v1/advisory_service.proto
  uavcr/v1/admin_service.proto)
# Client side of the standard health service (the server uses gRPC's built-in one).
set(UAVCR_SERVICE_PROTOS
  uavcr/v1/advisory_service.proto
  uavcr/v1/admin_service.proto
  grpc/health/v1/health.proto)
set(UAVCR_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${UAVCR_PROTO_OUT})

# uavcr_protoc(OUT_VAR EXT PLUGIN_ARGS... ): one protoc run per file, sources in OUT_VAR.
function(uavcr_protoc out_var kind)
  set(srcs)
  foreach(rel ${ARGN})
    get_filename_component(stem ${rel} NAME_WE)
    get_filename_component(rel_dir ${rel} DIRECTORY)
    set(base ${UAVCR_PROTO_OUT}/${rel_dir}/${stem})
    if(kind STREQUAL "messages")
      set(outs ${base}.pb.cc ${base}.pb.h)
      set(args --cpp_out=${UAVCR_PROTO_OUT})
      set(deps)
    else()
      get_target_property(plugin gRPC::grpc_cpp_plugin LOCATION)
      set(outs ${base}.grpc.pb.cc ${base}.grpc.pb.h)
      set(args --grpc_out=${UAVCR_PROTO_OUT} --plugin=protoc-gen-grpc=${plugin})
      set(deps gRPC::grpc_cpp_plugin)
    endif()
    add_custom_command(
      OUTPUT ${outs}
      COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR} ${args}
              ${CMAKE_CURRENT_SOURCE_DIR}/${rel}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${rel} protobuf::protoc ${deps}
      COMMENT "protoc ${kind} ${stem}.proto"
      VERBATIM)
    list(APPEND srcs ${outs})
  endforeach()
  set(${out_var} ${srcs} PARENT_SCOPE)
endfunction()

uavcr_protoc(UAVCR_MESSAGE_SRCS messages ${UAVCR_MESSAGE_PROTOS} grpc/health/v1/health.proto)
add_library(uavcr_proto_messages STATIC ${UAVCR_MESSAGE_SRCS})
add_library(uavcr::proto_messages ALIAS uavcr_proto_messages)
target_include_directories(uavcr_proto_messages SYSTEM PUBLIC ${UAVCR_PROTO_OUT})
target_compile_features(uavcr_proto_messages PUBLIC cxx_std_20)
target_link_libraries(uavcr_proto_messages PUBLIC protobuf::libprotobuf)

if(NOT UAVCR_WITH_GRPC)
  return()
endif()
find_package(gRPC CONFIG REQUIRED)
uavcr_protoc(UAVCR_GRPC_SRCS grpc ${UAVCR_SERVICE_PROTOS})
add_library(uavcr_proto_grpc STATIC ${UAVCR_GRPC_SRCS})
add_library(uavcr::proto_grpc ALIAS uavcr_proto_grpc)
target_compile_features(uavcr_proto_grpc PUBLIC cxx_std_20)
target_link_libraries(uavcr_proto_grpc PUBLIC uavcr::proto_messages gRPC::grpc++)
