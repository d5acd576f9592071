#include "core/policy.h"

#include <gtest/gtest.h>

namespace uavcr {
namespace {

TEST(PolicyTest, ActionTrackTurnsByTheStepAndWraps) {
  EXPECT_EQ(ActionTrackDeg(90.0, Action::kLeft), 75.0);
  EXPECT_EQ(ActionTrackDeg(90.0, Action::kRight), 105.0);
  EXPECT_EQ(ActionTrackDeg(90.0, Action::kNone), 90.0);
  EXPECT_EQ(ActionTrackDeg(350.0, Action::kRight), 5.0);
  EXPECT_EQ(ActionTrackDeg(5.0, Action::kLeft), 350.0);
  EXPECT_EQ(ActionTrackDeg(345.0, Action::kRight), 0.0);
}

}  // namespace
}  // namespace uavcr
