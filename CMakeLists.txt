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

option(UAVCR_WITH_TORCH "Build the LibTorch parts: model/torch (the DGN network) and uavcr-train" ON)
option(UAVCR_WITH_GRPC "Build the gRPC parts: the service stubs, uavcr-server and uavcr-sim" ON)
option(UAVCR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(UAVCR_TSAN "Build with ThreadSanitizer" OFF)
option(UAVCR_FUZZ "Build libFuzzer targets (needs clang)" OFF)
include(CTest)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for our own targets only; system headers come in as SYSTEM includes.
add_library(uavcr_warnings INTERFACE)
target_compile_options(uavcr_warnings INTERFACE -Wall -Wextra -Wpedantic)
# The locking contracts (ABSL_GUARDED_BY over core/mutex.h) are checked wherever clang builds,
# the sanitizer builds of deploy/hardening.sh among them.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(uavcr_warnings INTERFACE -Wthread-safety -Werror=thread-safety)
endif()

if(UAVCR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(UAVCR_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Folders in the order of what they may use (ARCHITECTURE.md); a folder is a library.
add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(io)
add_subdirectory(cli)
add_subdirectory(report)
add_subdirectory(model)
add_subdirectory(tools)
add_subdirectory(trainer)
if(UAVCR_WITH_GRPC)
  add_subdirectory(server)
  add_subdirectory(simclient)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
