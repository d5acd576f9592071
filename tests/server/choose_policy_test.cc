// ChoosePolicy: the policy and the shield that decide one request come from the servable as
// loaded; no request builds a shield of its own.
#include <gtest/gtest.h>

#include <memory>

#include "core/action_set.h"
#include "core/policy_registry.h"
#include "server/pipeline.h"

namespace uavcr::server {
namespace {

std::shared_ptr<ServableModel> Servable(bool with_shield) {
  auto s = std::make_shared<ServableModel>();
  s->id = ModelVersionId{"dgn", 7};
  // Any policy stands in for the DGN: ChoosePolicy only hands it on.
  s->policy = PolicyRegistry::Baselines().Make("mvp", SeparationParams{});
  if (with_shield) s->shielded_policy = MakeShielded(s->policy);
  return s;
}

TEST(ChoosePolicyTest, TheModelAndItsShieldAreTheOnesLoaded) {
  const BaselinePolicies baselines;
  const std::shared_ptr<const ServableModel> model = Servable(true);
  for (const char* requested : {"", "dgn"}) {
    absl::StatusOr<PolicyChoice> c =
        ChoosePolicy(requested, model, FallbackPolicy::kMvp, baselines);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->policy, model->policy.get());
    EXPECT_EQ(c->shielded, model->shielded_policy);
    EXPECT_EQ(c->model, model);
    EXPECT_FALSE(c->fallback);
  }
}

TEST(ChoosePolicyTest, AServableWithoutItsShieldIsRefusedNotPatched) {
  const BaselinePolicies baselines;
  absl::StatusOr<PolicyChoice> c =
      ChoosePolicy("", Servable(false), FallbackPolicy::kMvp, baselines);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInternal);
  EXPECT_NE(c.status().message().find("dgn/7"), std::string::npos) << c.status();
}

TEST(ChoosePolicyTest, ABaselineComesWithItsServerWideShield) {
  const BaselinePolicies baselines;
  absl::StatusOr<PolicyChoice> c = ChoosePolicy("mvp", nullptr, FallbackPolicy::kMvp, baselines);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_NE(c->shielded, nullptr);
  absl::StatusOr<PolicyChoice> again =
      ChoosePolicy("mvp", nullptr, FallbackPolicy::kMvp, baselines);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(c->shielded, again->shielded);
}

// While a model serves, a baseline asked for by name acts with the model's action set (the
// policies `uavcr-train eval` puts beside it); the fallback and a server without a model act
// with the paper's.
TEST(ChoosePolicyTest, ABaselineActsWithTheServedModelsActionSet) {
  const ActionSet& seven = *ActionSet::Builtin("turns15_45_speed");
  const BaselinePolicies server_baselines;
  auto model = Servable(true);
  model->baselines = std::make_shared<const BaselinePolicies>(seven);
  const std::shared_ptr<const ServableModel> served = model;
  for (const char* name : {"mvp", "mvp_continuous", "none"}) {
    absl::StatusOr<PolicyChoice> c =
        ChoosePolicy(name, served, FallbackPolicy::kMvp, server_baselines);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->policy->actions(), seven) << name;
    EXPECT_EQ(c->shielded->actions(), seven) << name;
    EXPECT_EQ(c->policy, model->baselines->Get(name)) << name;
    absl::StatusOr<PolicyChoice> alone =
        ChoosePolicy(name, nullptr, FallbackPolicy::kMvp, server_baselines);
    ASSERT_TRUE(alone.ok()) << alone.status();
    EXPECT_EQ(alone->policy->actions(), ActionSet::Paper()) << name;
  }
  absl::StatusOr<PolicyChoice> fallback =
      ChoosePolicy("", nullptr, FallbackPolicy::kMvp, server_baselines);
  ASSERT_TRUE(fallback.ok());
  EXPECT_EQ(fallback->policy->actions(), ActionSet::Paper());
}

}  // namespace
}  // namespace uavcr::server
