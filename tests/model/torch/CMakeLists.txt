# The LibTorch network against the Eigen inference of core.
uavcr_add_test(model_torch_dgn_equivalence_test SOURCES dgn_equivalence_test.cc
               LIBS uavcr::model_torch)
