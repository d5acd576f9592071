# uavcr::model: the model directory format (weights file, checksum, model.json, loader,
# writer) over the Eigen inference of core. No LibTorch: the server links it without torch
# headers. model/torch/ adds the LibTorch network with UAVCR_WITH_TORCH.
find_package(OpenSSL REQUIRED)
find_package(absl CONFIG REQUIRED)
add_library(uavcr_model STATIC
  sha256.cc
  weights_file.cc
  model_store.cc
  model_writer.cc)
add_library(uavcr::model ALIAS uavcr_model)
target_compile_features(uavcr_model PUBLIC cxx_std_20)
target_link_libraries(uavcr_model
  PUBLIC uavcr::core uavcr::proto_messages absl::status absl::statusor
  PRIVATE uavcr::io OpenSSL::Crypto absl::strings uavcr_warnings)

if(UAVCR_WITH_TORCH)
  add_subdirectory(torch)
endif()
