# uavcr::cli: the one flag parser of every binary.
find_package(absl CONFIG REQUIRED)
add_library(uavcr_cli STATIC dispatch.cc flag_table.cc values.cc)
add_library(uavcr::cli ALIAS uavcr_cli)
target_compile_features(uavcr_cli PUBLIC cxx_std_20)
target_include_directories(uavcr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_cli PUBLIC absl::status absl::statusor absl::strings absl::time
                      PRIVATE uavcr_warnings)

# uavcr::cli_revision: BuildRevision() (revision.h), written at every build by
# write_revision.cmake; only the binaries that print or record it link it.
set(UAVCR_REVISION_CC ${CMAKE_CURRENT_BINARY_DIR}/revision.cc)
add_custom_target(uavcr_revision_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${UAVCR_REVISION_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/write_revision.cmake
  BYPRODUCTS ${UAVCR_REVISION_CC}
  VERBATIM)
add_library(uavcr_cli_revision STATIC ${UAVCR_REVISION_CC})
add_library(uavcr::cli_revision ALIAS uavcr_cli_revision)
add_dependencies(uavcr_cli_revision uavcr_revision_stamp)
target_include_directories(uavcr_cli_revision PUBLIC ${PROJECT_SOURCE_DIR})
