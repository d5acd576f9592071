# Tests of the flag parser (uavcr::cli).
uavcr_add_test(cli_flag_table_test SOURCES flag_table_test.cc LIBS uavcr::cli)
uavcr_add_test(cli_revision_test SOURCES revision_test.cc LIBS uavcr::cli_revision)
