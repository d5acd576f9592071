# The service's tests: unit tests of server/ and in-process servers on 127.0.0.1:0.
# One binary (server_test) for all of them: one link of gRPC instead of one per file.
if(NOT TARGET uavcr::server)
  return()
endif()

set(UAVCR_SERVER_TEST_SOURCES
  action_set_serving_test.cc
  admin_service_test.cc
  advisory_service_test.cc
  choose_policy_test.cc
  config_test.cc
  convert_test.cc
  hot_swap_test.cc
  log_test.cc
  metrics_test.cc
  model_paths_test.cc
  model_registry_test.cc
  model_source_test.cc
  tls_test.cc
  validate_test.cc
  work_pool_test.cc)
set(UAVCR_SERVER_TEST_LIBS uavcr::server uavcr::test_server uavcr::test_process
    uavcr::test_models)
uavcr_add_test(server_test SOURCES ${UAVCR_SERVER_TEST_SOURCES} LIBS ${UAVCR_SERVER_TEST_LIBS})
