# uavcr::core: the domain library. Eigen and the standard library only (ARCHITECTURE.md).
add_library(uavcr_core STATIC
  action_set.cc
  angles.cc
  city.cc
  city_patch.cc
  conflict_graph.cc
  cpa.cc
  detection.cc
  dgn_eigen.cc
  episode.cc
  features.cc
  flight_path.cc
  geodesy.cc
  mvp.cc
  policy.cc
  policy_registry.cc
  random.cc
  resume.cc
  reward.cc
  route.cc
  route_path.cc
  scenario.cc
  fork_join.cc
  shield.cc
  shield_plans.cc
  simulator.cc
  traffic.cc)
add_library(uavcr::core ALIAS uavcr_core)
target_include_directories(uavcr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(uavcr_core PUBLIC cxx_std_20)
target_link_libraries(uavcr_core PUBLIC Eigen3::Eigen PRIVATE uavcr_warnings)
