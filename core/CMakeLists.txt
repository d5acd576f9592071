# uavcr::core: the domain library. Eigen only (see ARCHITECTURE.md).
file(GLOB UAVCR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(uavcr_core STATIC ${UAVCR_CORE_SOURCES})
add_library(uavcr::core ALIAS uavcr_core)
target_include_directories(uavcr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(uavcr_core PUBLIC cxx_std_20)
target_link_libraries(uavcr_core PUBLIC Eigen3::Eigen PRIVATE uavcr_warnings)
