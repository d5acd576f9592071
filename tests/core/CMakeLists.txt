# One test binary per *_test.cc file.
file(GLOB UAVCR_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${UAVCR_CORE_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  uavcr_add_test(core_${stem} SOURCES ${src} LIBS uavcr::core)
endforeach()
