# Shared test helpers (tests/support/). Header-only helpers (http_get.h, json_lite.h,
# fake_clock.h) need no target: include them from the repository root. Each library here is
# one concern, linked only by the suites that use it.
find_package(absl CONFIG REQUIRED)

# ScopedTempDir, ChildProcess (spawn a binary, read its stderr), openssl-made certificates.
add_library(uavcr_test_process STATIC temp_dir.cc subprocess.cc tls_certs.cc)
add_library(uavcr::test_process ALIAS uavcr_test_process)
target_include_directories(uavcr_test_process PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(uavcr_test_process PUBLIC cxx_std_20)
target_link_libraries(uavcr_test_process
  PUBLIC absl::status absl::statusor absl::time absl::strings
  PRIVATE uavcr_warnings)

# Small random-weight model versions written through the model store's writer.
add_library(uavcr_test_models STATIC test_models.cc)
add_library(uavcr::test_models ALIAS uavcr_test_models)
target_link_libraries(uavcr_test_models PUBLIC uavcr::model PRIVATE uavcr_warnings)

# An in-process uavcr-server on 127.0.0.1:0 ports, its clients and helpers.
if(TARGET uavcr::server)
  add_library(uavcr_test_server STATIC server_harness.cc)
  add_library(uavcr::test_server ALIAS uavcr_test_server)
  target_link_libraries(uavcr_test_server PUBLIC uavcr::server uavcr::test_process
                        PRIVATE uavcr_warnings)
endif()
