#include "trainer/learner.h"

#include "absl/strings/str_cat.h"
#include "trainer/dqn_learner.h"
#include "trainer/eigen_learner.h"

namespace uavcr::trainer {

std::shared_ptr<const DgnEigen> Learner::ActingNet() const {
  std::string error;
  // Export() has the shapes of options().config: Create cannot fail here.
  return DgnEigen::Create(options().config, Export(), &error);
}

absl::StatusOr<std::unique_ptr<Learner>> CreateLearner(const std::string& backend,
                                                       const LearnerOptions& options) {
  if (backend == "eigen") {
    auto l = EigenLearner::Create(options);
    if (!l.ok()) return l.status();
    return std::unique_ptr<Learner>(std::move(*l));
  }
  if (backend == "torch") {
    auto l = DqnLearner::Create(options);
    if (!l.ok()) return l.status();
    return std::unique_ptr<Learner>(std::move(*l));
  }
  return absl::InvalidArgumentError(
      absl::StrCat("learner backend \"", backend, "\" is not eigen or torch"));
}

}  // namespace uavcr::trainer
