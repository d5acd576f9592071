# Tests of the command-line flag parser (core/dgn/flags.h, uavcr::cli).
if(NOT TARGET uavcr::cli)
  return()
endif()
uavcr_add_test(cli_flags_test SOURCES flags_test.cc LIBS uavcr::cli)
