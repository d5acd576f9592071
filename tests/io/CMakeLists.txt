# Tests of uavcr::io: core types <-> uavcr.v1 messages in files.
foreach(name eval_set scenario_file text_file uav_mapping)
  uavcr_add_test(io_${name}_test SOURCES ${name}_test.cc LIBS uavcr::io uavcr::test_process)
endforeach()
