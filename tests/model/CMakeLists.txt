# Tests of the model directory format (uavcr::model, no LibTorch), then model/torch.
uavcr_add_test(model_weights_file_test SOURCES weights_file_test.cc LIBS uavcr::model)
uavcr_add_test(model_model_store_test SOURCES model_store_test.cc LIBS uavcr::model)
if(TARGET uavcr::model_torch)
  add_subdirectory(torch)
endif()
