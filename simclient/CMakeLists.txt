# uavcr::simclient: the simulated-traffic client library (advisories to decisions,
# BlueSky .scn, load test, hot-swap drill, closed-loop flights) and <build>/bin/uavcr-sim.
find_package(absl CONFIG REQUIRED)

add_library(uavcr_simclient STATIC
  admin_command.cc
  atmosphere.cc
  bluesky_scn.cc
  channels.cc
  commands.cc
  fly.cc
  health_command.cc
  latency_histogram.cc
  load_generator.cc
  request_pool.cc
  shield_option.cc
  swap_drill.cc
  traffic_mapping.cc)
add_library(uavcr::simclient ALIAS uavcr_simclient)
target_compile_features(uavcr_simclient PUBLIC cxx_std_20)
target_link_libraries(uavcr_simclient
  PUBLIC uavcr::core uavcr::proto_grpc uavcr::io uavcr::report uavcr::cli absl::status absl::statusor
         absl::core_headers absl::synchronization absl::time
  PRIVATE absl::strings absl::str_format uavcr_warnings)

add_executable(uavcr-sim main.cc)
target_link_libraries(uavcr-sim PRIVATE uavcr::simclient absl::synchronization uavcr_warnings)
