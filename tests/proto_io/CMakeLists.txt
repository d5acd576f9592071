# Tests of core <-> uavcr.v1 messages in files (core/dgn, uavcr::proto_io).
if(NOT TARGET uavcr::proto_io)
  return()
endif()

foreach(name scenario_file uav_mapping)
  uavcr_add_test(proto_io_${name}_test SOURCES ${name}_test.cc
                 LIBS uavcr::proto_io uavcr::test_process)
endforeach()
