# Tests of the simulated-traffic client. The pure ones always build; the ones that need a live
# service run an in-process uavcr-server (tests/support/server_harness.h) when it is part of
# the build.
if(NOT TARGET uavcr::simclient)
  return()
endif()

foreach(name bluesky_scn commands latency_histogram shield_option traffic_mapping)
  uavcr_add_test(simclient_${name}_test SOURCES ${name}_test.cc
                 LIBS uavcr::simclient uavcr::test_process)
endforeach()

if(TARGET uavcr::test_server)
  foreach(name admin_command load_generator fly swap_drill)
    uavcr_add_test(simclient_${name}_test SOURCES ${name}_test.cc
                   LIBS uavcr::simclient uavcr::test_server uavcr::test_models)
  endforeach()
endif()

# End to end with the binaries (uavcr-server, uavcr-sim, and the in-process evaluations
# uavcr-train eval / uavcr-baselines when they are part of the build).
if(TARGET uavcr-server)
  uavcr_add_test(simclient_fly_eval_e2e_test SOURCES fly_eval_e2e_test.cc
                 LIBS uavcr::simclient uavcr::test_process uavcr::test_models)
  add_dependencies(simclient_fly_eval_e2e_test uavcr-server uavcr-sim)
  foreach(tool uavcr-train uavcr-baselines)
    if(TARGET ${tool})
      add_dependencies(simclient_fly_eval_e2e_test ${tool})
    endif()
  endforeach()
endif()
