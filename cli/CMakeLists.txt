# uavcr::cli: the one flag parser of every binary.
find_package(absl CONFIG REQUIRED)
add_library(uavcr_cli STATIC dispatch.cc flag_table.cc flags.cc values.cc)
add_library(uavcr::cli ALIAS uavcr_cli)
target_compile_features(uavcr_cli PUBLIC cxx_std_20)
target_include_directories(uavcr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_cli PUBLIC absl::status absl::statusor absl::strings absl::time
                      PRIVATE uavcr_warnings)
