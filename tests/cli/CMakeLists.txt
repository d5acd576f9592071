# Tests of the flag parser (uavcr::cli).
uavcr_add_test(cli_flags_test SOURCES flags_test.cc LIBS uavcr::cli)
uavcr_add_test(cli_flag_table_test SOURCES flag_table_test.cc LIBS uavcr::cli)
