# uavcr::report: what the front doors show people and scripts: the episode SVG, evaluation
# summaries as a table and as JSON, and the one JSON writer of every report. Core types only.
add_library(uavcr_report STATIC
  episode_svg.cc
  json_writer.cc
  summary.cc)
add_library(uavcr::report ALIAS uavcr_report)
target_compile_features(uavcr_report PUBLIC cxx_std_20)
target_link_libraries(uavcr_report PUBLIC uavcr::core PRIVATE uavcr_warnings)
