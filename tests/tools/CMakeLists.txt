# uavcr-model, run as a binary.
uavcr_add_test(tools_model_tool_test SOURCES model_tool_test.cc LIBS uavcr::test_process)
add_dependencies(tools_model_tool_test uavcr-model)
