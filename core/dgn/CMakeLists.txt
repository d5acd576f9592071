# uavcr::dgn_store: the model directory format (weights file, checksum, loader, writer) over
# Eigen inference; no LibTorch, so the server links it without compiling torch headers.
# uavcr::dgn: the LibTorch network (training and reference inference) on top of it, only
# with UAVCR_WITH_TORCH.
find_package(OpenSSL REQUIRED)
find_package(absl CONFIG REQUIRED)

add_library(uavcr_dgn_store STATIC
  sha256.cc
  weights_file.cc
  model_store.cc
  model_writer.cc)
add_library(uavcr::dgn_store ALIAS uavcr_dgn_store)
target_compile_features(uavcr_dgn_store PUBLIC cxx_std_20)
target_link_libraries(uavcr_dgn_store
  PUBLIC uavcr::core uavcr::proto absl::status absl::statusor
  PRIVATE uavcr::proto_io OpenSSL::Crypto absl::strings uavcr_warnings)

# uavcr-model: inspect and validate model directories without LibTorch.
add_executable(uavcr-model model_tool_main.cc)
target_link_libraries(uavcr-model PRIVATE uavcr::dgn_store uavcr_warnings)

if(NOT UAVCR_WITH_TORCH)
  return()
endif()
find_package(Torch REQUIRED)
# Torch's imported targets are directory-scoped; consumers elsewhere (tests, trainer, bench)
# see them through uavcr::dgn, so make them global.
foreach(t torch torch_cpu torch_cpu_library torch_library c10 caffe2::mkl caffe2::openmp)
  if(TARGET ${t})
    get_target_property(imported ${t} IMPORTED)
    if(imported)
      set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
    endif()
  endif()
endforeach()
add_library(uavcr_dgn STATIC network.cc)
add_library(uavcr::dgn ALIAS uavcr_dgn)
target_compile_features(uavcr_dgn PUBLIC cxx_std_20)
target_link_libraries(uavcr_dgn PUBLIC uavcr::dgn_store ${TORCH_LIBRARIES} PRIVATE uavcr_warnings)
