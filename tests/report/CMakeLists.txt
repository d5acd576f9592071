# Tests of uavcr::report: the episode SVG and the summaries.
uavcr_add_test(report_episode_svg_test SOURCES episode_svg_test.cc LIBS uavcr::report)
