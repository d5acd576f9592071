# One benchmark binary, <build>/bin/uavcr-bench; each component adds a *_bench.cc here.
set(UAVCR_BENCH_SOURCES core_detect_bench.cc core_resume_bench.cc core_shield_bench.cc
    shield_served_bench.cc)
# shield_served_bench loads the bundled default model from the source tree.
set(UAVCR_BENCH_LIBS uavcr::core uavcr::model)
# The DGN benchmarks compare the Eigen inference with LibTorch's.
if(TARGET uavcr::model_torch)
  list(APPEND UAVCR_BENCH_SOURCES dgn_eigen_bench.cc)
  list(APPEND UAVCR_BENCH_LIBS uavcr::model_torch)
endif()
add_executable(uavcr-bench ${UAVCR_BENCH_SOURCES})
target_link_libraries(uavcr-bench PRIVATE ${UAVCR_BENCH_LIBS} benchmark::benchmark benchmark::benchmark_main uavcr_warnings)
target_compile_definitions(uavcr-bench PRIVATE UAVCR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(uavcr-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
