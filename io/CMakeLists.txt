# uavcr::io: core types <-> uavcr.v1 messages, the checks of fields and the bounds of routes,
# scenario files and the evaluation set, the one JSON form of messages, whole-file helpers.
# Messages only: no RPC.
find_package(absl CONFIG REQUIRED)
add_library(uavcr_io STATIC
  eval_set.cc
  field_check.cc
  message_json.cc
  route_check.cc
  scenario_file.cc
  text_file.cc
  uav_mapping.cc)
add_library(uavcr::io ALIAS uavcr_io)
target_compile_features(uavcr_io PUBLIC cxx_std_20)
target_link_libraries(uavcr_io
  PUBLIC uavcr::core uavcr::proto_messages absl::status absl::statusor
  PRIVATE absl::strings uavcr_warnings)
