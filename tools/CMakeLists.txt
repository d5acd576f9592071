# uavcr-model: inspect and validate model directories without LibTorch.
find_package(absl CONFIG REQUIRED)
add_executable(uavcr-model model_main.cc)
target_link_libraries(uavcr-model
  PRIVATE uavcr::model uavcr::cli absl::strings absl::str_format uavcr_warnings)
