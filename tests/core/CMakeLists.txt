# One test binary per file of core/.
foreach(stem
    action_set_policies_test
    action_set_test
    angles_test
    city_patch_test
    bluesky_vectors_test
    conflict_graph_test
    cpa_test
    detection_test
    dgn_eigen_test
    episode_test
    features_test
    flight_path_test
    geodesy_test
    manoeuvre_test
    mvp_test
    policy_test
    policy_registry_test
    random_test
    resume_test
    reward_test
    route_test
    scenario_test
    shield_test
    simulator_test)
  uavcr_add_test(core_${stem} SOURCES ${stem}.cc LIBS uavcr::core)
endforeach()
