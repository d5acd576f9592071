# Trainer tests: units (no LibTorch in the test sources), the Eigen learner against LibTorch
# autograd, and short end-to-end training runs.
# uavcr::trainer_train exists only with UAVCR_WITH_TORCH.
if(NOT TARGET uavcr::trainer_train)
  return()
endif()
uavcr_add_test(trainer_units_test SOURCES units_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_n_step_test SOURCES n_step_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_eigen_learner_test SOURCES eigen_learner_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_train_run_test SOURCES train_run_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_train_command_test SOURCES train_command_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_ranks_test SOURCES ranks_test.cc
  LIBS uavcr::trainer_train uavcr::test_process)
uavcr_add_test(trainer_curriculum_test SOURCES curriculum_test.cc LIBS uavcr::trainer_train)
uavcr_add_test(trainer_episode_mix_test SOURCES episode_mix_test.cc LIBS uavcr::trainer_train)
