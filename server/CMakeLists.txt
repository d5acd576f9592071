# uavcr::server: the gRPC service as a library (tests run it in process); uavcr-server: main.
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)

if(NOT TARGET gRPC::grpc++_reflection)
  message(FATAL_ERROR "gRPC::grpc++_reflection is missing from the gRPC CMake config")
endif()

add_library(uavcr_server STATIC
  admin_service.cc
  advisory_service.cc
  config.cc
  fallback_policy.cc
  convert.cc
  log.cc
  metrics.cc
  metrics_http.cc
  model_loader.cc
  model_paths.cc
  model_registry.cc
  model_source.cc
  pipeline.cc
  proto_time.cc
  servable.cc
  server.cc
  serving_state.cc
  shield_stage.cc
  status_util.cc
  tls.cc
  validate.cc
  work_pool.cc)
add_library(uavcr::server ALIAS uavcr_server)
target_compile_features(uavcr_server PUBLIC cxx_std_20)
target_include_directories(uavcr_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_server
  PUBLIC uavcr::core uavcr::proto_grpc uavcr::io uavcr::model uavcr::cli uavcr::cli_revision gRPC::grpc++ gRPC::grpc++_reflection
         prometheus-cpp::core
         absl::status absl::statusor absl::time absl::strings absl::core_headers
         absl::synchronization
  PRIVATE uavcr_warnings)
target_compile_definitions(uavcr_server PRIVATE UAVCR_VERSION="${PROJECT_VERSION}")

add_executable(uavcr-server main.cc)
target_link_libraries(uavcr-server PRIVATE uavcr::server absl::synchronization uavcr_warnings)
