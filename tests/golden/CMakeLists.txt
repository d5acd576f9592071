# Golden figures of the bundled models and the baselines on a fixed scenario file.
uavcr_add_test(golden_test SOURCES golden_test.cc LIBS uavcr::model uavcr::io)
