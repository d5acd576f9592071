# uavcr::model_torch: the DGN in LibTorch (training and reference inference), the only
# LibTorch code of the libraries.
find_package(Torch REQUIRED)
# Torch's imported targets are directory-scoped; consumers elsewhere (tests, trainer, bench)
# see them through uavcr::model_torch, so make them global.
foreach(t torch torch_cpu torch_cpu_library torch_library c10 caffe2::mkl caffe2::openmp)
  if(TARGET ${t})
    get_target_property(imported ${t} IMPORTED)
    if(imported)
      set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
    endif()
  endif()
endforeach()
add_library(uavcr_model_torch STATIC network.cc)
add_library(uavcr::model_torch ALIAS uavcr_model_torch)
target_compile_features(uavcr_model_torch PUBLIC cxx_std_20)
target_link_libraries(uavcr_model_torch PUBLIC uavcr::model ${TORCH_LIBRARIES} PRIVATE uavcr_warnings)
