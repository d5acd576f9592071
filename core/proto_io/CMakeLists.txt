# uavcr::proto_io: core types <-> uavcr.v1 messages in files (scenario sets, the JSON form of
# messages, whole-file I/O). Messages only: no gRPC calls, no LibTorch, so the trainer, the
# model store and the client share one scenario-file format without depending on each other.
find_package(absl CONFIG REQUIRED)

add_library(uavcr_proto_io STATIC
  message_json.cc
  scenario_file.cc
  text_file.cc
  uav_mapping.cc)
add_library(uavcr::proto_io ALIAS uavcr_proto_io)
target_compile_features(uavcr_proto_io PUBLIC cxx_std_20)
target_link_libraries(uavcr_proto_io
  PUBLIC uavcr::core uavcr::proto absl::status absl::statusor
  PRIVATE absl::strings uavcr_warnings)
