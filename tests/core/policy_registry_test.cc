#include "core/policy_registry.h"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/dgn_eigen.h"
#include "core/features.h"
#include "core/mvp.h"
#include "tests/support/small_dgn.h"

namespace uavcr {
namespace {

TEST(PolicyRegistryTest, BaselineNamesRoundTrip) {
  const PolicyRegistry& registry = PolicyRegistry::Baselines();
  EXPECT_EQ(registry.Names(), (std::vector<std::string>{"none", "mvp", "mvp_continuous"}));
  for (const std::string& name : registry.Names()) {
    EXPECT_TRUE(registry.Contains(name));
    const std::unique_ptr<Policy> policy = registry.Make(name, SeparationParams{});
    ASSERT_NE(policy, nullptr) << name;
    EXPECT_EQ(policy->Name(), name);
  }
}

TEST(PolicyRegistryTest, ContinuousIsRightForEveryBaseline) {
  const PolicyRegistry& registry = PolicyRegistry::Baselines();
  EXPECT_FALSE(registry.Make("none", {})->continuous());
  EXPECT_FALSE(registry.Make("mvp", {})->continuous());
  EXPECT_TRUE(registry.Make("mvp_continuous", {})->continuous());
}

TEST(PolicyRegistryTest, UnknownNameIsAnErrorThatListsTheKnownOnes) {
  std::string error;
  EXPECT_FALSE(PolicyRegistry::Baselines().Contains("dgn"));
  EXPECT_EQ(PolicyRegistry::Baselines().Make("dgn", {}, &error), nullptr);
  EXPECT_EQ(error, "unknown policy \"dgn\" (known: none, mvp, mvp_continuous)");
  EXPECT_EQ(PolicyRegistry::Baselines().Make("", {}), nullptr);  // no error asked for
}

TEST(PolicyRegistryTest, TheHolderOfAModelRegistersTheDgn) {
  std::string problem;
  std::shared_ptr<const DgnEigen> net =
      test_support::SmallDgnNet(FeatureSet::kRelative, kNumActions, 3, &problem);
  ASSERT_NE(net, nullptr) << problem;
  PolicyRegistry registry = PolicyRegistry::Baselines();
  registry.Register(kDgnPolicyName, [net](const SeparationParams& separation) {
    return std::make_unique<DgnPolicy>(net, FeatureSet::kRelative, separation);
  });
  EXPECT_EQ(registry.Names().back(), "dgn");
  EXPECT_FALSE(PolicyRegistry::Baselines().Contains("dgn"));  // the shared one is untouched
  SeparationParams separation;
  separation.radius_m = 300.0;
  const std::unique_ptr<Policy> dgn = registry.Make("dgn", separation);
  ASSERT_NE(dgn, nullptr);
  EXPECT_EQ(dgn->Name(), "dgn");
  EXPECT_FALSE(dgn->continuous());
  EXPECT_EQ(static_cast<const DgnPolicy&>(*dgn).separation().radius_m, 300.0);
}

TEST(PolicyRegistryTest, RegisteringANameAgainReplacesItsFactoryInPlace) {
  PolicyRegistry registry = PolicyRegistry::Baselines();
  registry.Register("mvp", [](const SeparationParams&) {
    return std::make_unique<MvpPolicy>(MvpOptions{.zone_factor = 2.0});
  });
  EXPECT_EQ(registry.Names(), PolicyRegistry::Baselines().Names());
  // A factory must build the policy of its own name.
  registry.Register("mvp", [](const SeparationParams&) { return std::make_unique<NonePolicy>(); });
  EXPECT_THROW(registry.Make("mvp", {}), std::logic_error);
}

}  // namespace
}  // namespace uavcr
