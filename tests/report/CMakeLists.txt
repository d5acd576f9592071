# Tests of uavcr::report: the episode SVG, the summaries and the JSON writer.
foreach(name episode_svg json_writer summary)
  uavcr_add_test(report_${name}_test SOURCES ${name}_test.cc LIBS uavcr::report)
endforeach()
