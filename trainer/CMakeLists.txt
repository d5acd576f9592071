# trainer/: the baseline evaluation (no LibTorch), then the DGN trainer (LibTorch, only with
# UAVCR_WITH_TORCH) on top. No gRPC: messages come from uavcr::proto_messages through io/model.
find_package(absl CONFIG REQUIRED)

# uavcr::trainer_evaluation: policies flown on an evaluation set, as a report (no LibTorch).
add_library(uavcr_trainer_evaluation STATIC evaluation.cc)
add_library(uavcr::trainer_evaluation ALIAS uavcr_trainer_evaluation)
target_compile_features(uavcr_trainer_evaluation PUBLIC cxx_std_20)
target_include_directories(uavcr_trainer_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_trainer_evaluation
  PUBLIC uavcr::core uavcr::io uavcr::report PRIVATE uavcr_warnings)

# uavcr-baselines: none / mvp / mvp_continuous on generated scenarios (the main job for now).
add_executable(uavcr-baselines baselines_main.cc)
target_link_libraries(uavcr-baselines
  PRIVATE uavcr::trainer_evaluation uavcr::report uavcr::io uavcr::core uavcr::cli uavcr_warnings)

if(NOT UAVCR_WITH_TORCH)
  return()
endif()

# --- uavcr-train (DGN training and evaluation) ---
# uavcr::trainer_train: everything of `uavcr-train`; only dqn_learner.cc and
# gloo_rank_group.cc (c10d, the ranks of data-parallel training) include torch.
add_library(uavcr_trainer_train STATIC
  curriculum.cc
  dqn_learner.cc
  eigen_learner.cc
  environment.cc
  episode_log.cc
  episode_mix.cc
  eval_command.cc
  gloo_rank_group.cc
  learner.cc
  n_step.cc
  plots.cc
  presets.cc
  rank_launcher.cc
  replay_buffer.cc
  stage_selection.cc
  train.cc
  train_command.cc)
add_library(uavcr::trainer_train ALIAS uavcr_trainer_train)
target_compile_features(uavcr_trainer_train PUBLIC cxx_std_20)
target_include_directories(uavcr_trainer_train PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavcr_trainer_train
  PUBLIC uavcr::core uavcr::cli uavcr::cli_revision uavcr::model_torch uavcr::model uavcr::io uavcr::report
         uavcr::trainer_evaluation absl::status
         absl::statusor absl::strings absl::str_format
  PRIVATE uavcr_warnings)
# The ranks call Gloo itself too (trainer/gloo_rank_group.cc), not only through c10d.
find_library(UAVCR_GLOO_LIBRARY gloo REQUIRED)
target_link_libraries(uavcr_trainer_train PRIVATE ${UAVCR_GLOO_LIBRARY})
# c10d's ProcessGroupGloo.hpp declares its classes only under USE_C10D_GLOO (Debian's
# libtorch_cpu is built with Gloo; its headers come from libgloo-dev).
set_source_files_properties(gloo_rank_group.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)

add_executable(uavcr-train train_main.cc)
target_link_libraries(uavcr-train PRIVATE uavcr::trainer_train uavcr_warnings)
