# core/dgn: what of core needs more than Eigen (ARCHITECTURE.md keeps the rest of core/ on
# Eigen alone), as separate targets so each consumer takes only what it uses:
#   uavcr::cli        the flag parser of uavcr-sim and uavcr-train (abseil)
#   uavcr::proto_io   core types <-> uavcr.v1 messages in files: scenario files, the JSON form
#                     of messages, whole-file I/O, traffic <-> snapshot (messages, no RPC)
#   uavcr::dgn_store  the model directory format (weights file, checksum, loader, writer) over
#                     Eigen inference; no LibTorch, so the server links it without torch headers
#   uavcr::dgn        the LibTorch network (training and reference inference), only with
#                     UAVCR_WITH_TORCH
find_package(OpenSSL REQUIRED)
find_package(absl CONFIG REQUIRED)

add_library(uavcr_cli STATIC flags.cc)
add_library(uavcr::cli ALIAS uavcr_cli)
target_compile_features(uavcr_cli PUBLIC cxx_std_20)
target_include_directories(uavcr_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_cli PUBLIC absl::status PRIVATE absl::strings uavcr_warnings)

add_library(uavcr_proto_io STATIC
  message_json.cc
  scenario_file.cc
  text_file.cc
  uav_mapping.cc)
add_library(uavcr::proto_io ALIAS uavcr_proto_io)
target_compile_features(uavcr_proto_io PUBLIC cxx_std_20)
target_link_libraries(uavcr_proto_io
  PUBLIC uavcr::core uavcr::proto absl::status absl::statusor
  PRIVATE absl::strings uavcr_warnings)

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
