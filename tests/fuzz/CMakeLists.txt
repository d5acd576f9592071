# libFuzzer targets (-DUAVCR_FUZZ=ON with clang; deploy/hardening.sh builds and runs them).
# Each target <name>_fuzzer has its seed corpus in corpus/<name>/ and a ctest
# fuzz_<name>_corpus that replays the corpus once (no mutation), so a saved crash input
# dropped into the corpus becomes a regression test. corpus/advisories_request/ holds the
# text protos of seeds/advisories_request/ encoded for the wire:
#   protoc -I proto --encode=uavcr.v1.GetAdvisoriesRequest uavcr/v1/advisory_service.proto \
#     < tests/fuzz/seeds/advisories_request/X.txtpb > tests/fuzz/corpus/advisories_request/X
# corpus/model_dir/ holds model.json + weights.bin of small models concatenated.
#
# Coverage instrumentation of the libraries comes from the configure step:
#   -DCMAKE_CXX_COMPILER=clang++ -DUAVCR_SANITIZE=ON -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UAVCR_FUZZ=ON needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
endif()

function(uavcr_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE ${ARG_LIBS} uavcr_warnings)
  target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_test(NAME fuzz_${name}_corpus
           COMMAND ${name}_fuzzer -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name}_corpus PROPERTIES TIMEOUT 300 LABELS fuzz)
  list(APPEND UAVCR_FUZZERS ${name}_fuzzer)
  set(UAVCR_FUZZERS ${UAVCR_FUZZERS} PARENT_SCOPE)
endfunction()

set(UAVCR_FUZZERS)
# Snapshot detection pipeline on core types (always available).
uavcr_add_fuzzer(traffic_pipeline LIBS uavcr::core)
# Model-file loader: the weights reader and the whole version directory.
uavcr_add_fuzzer(weights_file LIBS uavcr::model)
uavcr_add_fuzzer(model_dir LIBS uavcr::model)
# A GetAdvisoriesRequest from the wire through the service's validation and pipeline.
if(TARGET uavcr::server)
  uavcr_add_fuzzer(advisories_request LIBS uavcr::server)
endif()
# All fuzzers in one go: ninja -C <build> uavcr-fuzzers
add_custom_target(uavcr-fuzzers DEPENDS ${UAVCR_FUZZERS})
