# --- Prometheus end to end (deploy/): the real uavcr-server and a real Prometheus on
# loopback; skips itself when prometheus/promtool are not installed.
if(TARGET uavcr-server)
  find_package(gRPC CONFIG REQUIRED)
  find_package(absl CONFIG REQUIRED)
  uavcr_add_test(prometheus_e2e_test
    SOURCES prometheus_e2e_test.cc
    LIBS uavcr::test_process uavcr::test_models uavcr::proto_grpc gRPC::grpc++ absl::strings
         absl::time absl::status absl::statusor)
  add_dependencies(prometheus_e2e_test uavcr-server)
endif()

# --- uavcr-server end to end: the real binary, SIGTERM, exit status, logs.
if(TARGET uavcr-server)
  find_package(gRPC CONFIG REQUIRED)
  uavcr_add_test(server_e2e_test
    SOURCES server_e2e_test.cc
    LIBS uavcr::test_process uavcr::test_models uavcr::proto_grpc gRPC::grpc++)
  add_dependencies(server_e2e_test uavcr-server)
endif()

# --- The command-line convention on all five binaries: --help and an unknown flag.
uavcr_add_test(command_line_e2e_test
  SOURCES command_line_e2e_test.cc
  LIBS uavcr::test_process)
foreach(tool uavcr-server uavcr-sim uavcr-train uavcr-baselines uavcr-model)
  if(TARGET ${tool})
    add_dependencies(command_line_e2e_test ${tool})
  endif()
endforeach()

# --- uavcr-baselines: --action-set and --lookahead through the binary.
if(TARGET uavcr-baselines)
  uavcr_add_test(baselines_e2e_test
    SOURCES baselines_e2e_test.cc
    LIBS uavcr::test_process)
  add_dependencies(baselines_e2e_test uavcr-baselines)
endif()

# --- uavcr-train --ranks: the launcher, two ranks on loopback, a rank left alone.
if(TARGET uavcr-train)
  uavcr_add_test(train_ranks_e2e_test
    SOURCES train_ranks_e2e_test.cc
    LIBS uavcr::test_process absl::strings)
  add_dependencies(train_ranks_e2e_test uavcr-train)
endif()
