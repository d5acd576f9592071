cmake_minimum_required(VERSION 3.25)
project(uavcr VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(UAVCR_WITH_TORCH "Build the LibTorch parts (the DGN network of core/dgn, uavcr-train)" ON)
option(UAVCR_WITH_GRPC "Build the proto, server and simclient" ON)
option(UAVCR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(UAVCR_TSAN "Build with ThreadSanitizer" OFF)
option(UAVCR_FUZZ "Build libFuzzer targets (needs clang)" OFF)
include(CTest)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for our own targets only; system headers come in as SYSTEM includes.
add_library(uavcr_warnings INTERFACE)
target_compile_options(uavcr_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(UAVCR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(UAVCR_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Revision stamped into trained models' provenance.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE UAVCR_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT UAVCR_GIT_REVISION)
  set(UAVCR_GIT_REVISION "unknown")
endif()

# Components whose folder has no CMakeLists.txt yet are skipped.
function(uavcr_add_component dir)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endfunction()

uavcr_add_component(core)
if(UAVCR_WITH_GRPC)
  uavcr_add_component(proto)
  # core/dgn is core's one folder with dependencies beyond Eigen: with UAVCR_WITH_TORCH=OFF
  # it and trainer/ build their torch-free targets only.
  uavcr_add_component(core/dgn)
  uavcr_add_component(trainer)
  uavcr_add_component(server)
  uavcr_add_component(simclient)
endif()
if(BUILD_TESTING)
  uavcr_add_component(tests)
endif()
