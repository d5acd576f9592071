find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# Shared-test data lives beside the repository (../shared); tests skip when it is absent.
set(UAVCR_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared)

# uavcr_add_test(name SOURCES ... LIBS ...): one gtest binary, tests discovered into ctest.
function(uavcr_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main uavcr_warnings)
  target_compile_definitions(${name} PRIVATE
    UAVCR_SHARED_DIR="${UAVCR_SHARED_DIR}"
    UAVCR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UAVCR_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # Prefixed with the binary name, so `ctest -R core_` selects a component.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Mirrors the folders of the libraries and front doors, plus e2e/ (the real binaries) and
# bench/ (uavcr-bench).
foreach(dir support core io cli report model tools trainer server simclient e2e golden bench layering)
  add_subdirectory(${dir})
endforeach()

# libFuzzer targets, only with -DUAVCR_FUZZ=ON (clang).
if(UAVCR_FUZZ)
  add_subdirectory(fuzz)
endif()
