# Tests of the flag parser (uavcr::cli).
uavcr_add_test(cli_flags_test SOURCES flags_test.cc LIBS uavcr::cli)
