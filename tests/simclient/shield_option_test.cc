#include "simclient/shield_option.h"

#include <gtest/gtest.h>

namespace uavcr::sim {
namespace {

TEST(ShieldOption, ModesAreOnOffOrTheServersDefault) {
  EXPECT_EQ(ParseShieldMode(""), v1::SHIELD_MODE_UNSPECIFIED);
  EXPECT_EQ(ParseShieldMode("on"), v1::SHIELD_MODE_ON);
  EXPECT_EQ(ParseShieldMode("off"), v1::SHIELD_MODE_OFF);
  EXPECT_FALSE(ParseShieldMode("ON").has_value());
  EXPECT_FALSE(ParseShieldMode("yes").has_value());
}

TEST(ShieldOption, PlainNamesFlyUnshieldedAndTheSuffixTurnsTheShieldOn) {
  for (const char* name : {"", "dgn", "mvp", "mvp_continuous", "none"}) {
    const ShieldedPolicy p = SplitShieldSuffix(name);
    EXPECT_EQ(p.policy, name);
    EXPECT_EQ(p.shield, v1::SHIELD_MODE_OFF) << name;
  }
  EXPECT_EQ(SplitShieldSuffix("dgn+shield").policy, "dgn");
  EXPECT_EQ(SplitShieldSuffix("mvp_continuous+shield").policy, "mvp_continuous");
  EXPECT_EQ(SplitShieldSuffix("mvp+shield").shield, v1::SHIELD_MODE_ON);
  EXPECT_EQ(SplitShieldSuffix("+shield").policy, "");
  EXPECT_EQ(SplitShieldSuffix("+shield").shield, v1::SHIELD_MODE_ON);
}

TEST(ShieldOption, DecidedByNamesTheShield) {
  v1::DecisionSource source;
  source.set_policy("mvp");
  EXPECT_EQ(DecidedBy(source), "mvp");
  source.set_shield(true);
  EXPECT_EQ(DecidedBy(source), "mvp+shield");
}

}  // namespace
}  // namespace uavcr::sim
