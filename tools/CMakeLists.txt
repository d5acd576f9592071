# uavcr-model: inspect and validate model directories without LibTorch.
add_executable(uavcr-model model_main.cc)
target_link_libraries(uavcr-model PRIVATE uavcr::model uavcr_warnings)
