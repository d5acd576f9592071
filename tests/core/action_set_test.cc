#include "core/action_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/policy.h"

namespace uavcr {
namespace {

UavState At(double track, double speed, double alt = 100.0) {
  UavState u;
  u.track_deg = track;
  u.speed_mps = speed;
  u.alt_m = alt;
  return u;
}

TEST(ActionSetTest, PaperSetIsLeftNoneRightOfFifteenDegrees) {
  const ActionSet& p = ActionSet::Paper();
  ASSERT_EQ(p.size(), kNumActions);
  EXPECT_EQ(p.Name(0), "LEFT");
  EXPECT_EQ(p.Name(1), "NONE");
  EXPECT_EQ(p.Name(2), "RIGHT");
  EXPECT_EQ(p[0].track_change_deg, -kTurnStepDeg);
  EXPECT_EQ(p[2].track_change_deg, kTurnStepDeg);
  EXPECT_TRUE(p.is_paper());
  EXPECT_FALSE(p.commands_vertical());
  EXPECT_FALSE(p.changes_speed());
  EXPECT_EQ(p.BuiltinName(), "paper");
  EXPECT_EQ(*ActionSet::Builtin("paper"), p);
}

TEST(ActionSetTest, BuiltinsExtendThePaperSet) {
  const std::vector<std::string> names = ActionSet::BuiltinNames();
  EXPECT_EQ(names, (std::vector<std::string>{"paper", "turns15_45", "paper_speed", "paper_climb",
                                             "turns15_45_speed"}));
  for (const std::string& name : names) {
    const ActionSet* set = ActionSet::Builtin(name);
    ASSERT_NE(set, nullptr) << name;
    EXPECT_EQ(set->BuiltinName(), name);
    for (int a = 0; a < kNumActions; ++a) EXPECT_EQ((*set)[a], ActionSet::Paper()[a]) << name;
  }
  EXPECT_EQ(ActionSet::Builtin("nope"), nullptr);
  const ActionSet& turns = *ActionSet::Builtin("turns15_45");
  EXPECT_EQ(turns.size(), 5);
  EXPECT_EQ(turns.max_track_change_deg(), 45.0);
  EXPECT_TRUE(ActionSet::Builtin("paper_speed")->changes_speed());
  EXPECT_TRUE(ActionSet::Builtin("paper_climb")->commands_vertical());
}

TEST(ActionSetTest, PaperCommandsMatchActionTrackDegBitForBit) {
  const ActionSet& p = ActionSet::Paper();
  for (double track : {0.0, 7.3, 359.99, 180.0, 3.0}) {
    for (Action a : {Action::kLeft, Action::kNone, Action::kRight}) {
      const ActionCommand c = p.Command(At(track, 10.0), ActionIndex(a));
      EXPECT_EQ(c.track_deg, ActionTrackDeg(track, a));
      EXPECT_EQ(c.speed_mps, 10.0);
      EXPECT_FALSE(c.vertical_speed_mps.has_value());
    }
  }
}

TEST(ActionSetTest, SpeedChangesStayInTheAdvisableRangeAndNeverGoTheWrongWay) {
  const ActionSet& s = *ActionSet::Builtin("paper_speed");
  const int faster = s.Find("FASTER"), slower = s.Find("SLOWER");
  ASSERT_GE(faster, 3);
  ASSERT_GE(slower, 3);
  EXPECT_EQ(s.Command(At(0.0, 10.0), faster).speed_mps, 13.0);
  EXPECT_EQ(s.Command(At(0.0, 10.0), slower).speed_mps, 7.0);
  EXPECT_EQ(s.Command(At(0.0, 14.0), faster).speed_mps, kMaxSpeedMps);
  EXPECT_EQ(s.Command(At(0.0, 6.0), slower).speed_mps, kMinAdvisedSpeedMps);
  // Outside the range: not pushed further out, not pulled in by the other direction.
  EXPECT_EQ(s.Command(At(0.0, 17.0), faster).speed_mps, 17.0);
  EXPECT_EQ(s.Command(At(0.0, 3.0), slower).speed_mps, 3.0);
  EXPECT_EQ(s.Command(At(0.0, 17.0), slower).speed_mps, 14.0);
  EXPECT_EQ(s.Command(At(0.0, 10.0), 1).speed_mps, 10.0);
}

TEST(ActionSetTest, VerticalSetsCommandEveryActionsVerticalSpeed) {
  const ActionSet& c = *ActionSet::Builtin("paper_climb");
  EXPECT_EQ(c.Command(At(0.0, 10.0), c.Find("CLIMB")).vertical_speed_mps, kClimbRateMps);
  EXPECT_EQ(c.Command(At(0.0, 10.0), c.Find("DESCEND")).vertical_speed_mps, -kClimbRateMps);
  // NONE levels off; a turn flies level too.
  EXPECT_EQ(c.Command(At(0.0, 10.0), 1).vertical_speed_mps, 0.0);
  EXPECT_EQ(c.Command(At(0.0, 10.0), 0).vertical_speed_mps, 0.0);
}

TEST(ActionSetTest, SetActionFillsTargetsWhereTheActionSetsThem) {
  const ActionSet& s = *ActionSet::Builtin("paper_speed");
  UavDecision d;
  SetAction(s, At(90.0, 10.0), s.Find("FASTER"), &d);
  EXPECT_EQ(ActionIndex(d.action), s.Find("FASTER"));
  EXPECT_EQ(d.target_track_deg, 90.0);
  ASSERT_TRUE(d.target_speed_mps.has_value());
  EXPECT_EQ(*d.target_speed_mps, 13.0);
  EXPECT_FALSE(d.target_vertical_speed_mps.has_value());
  SetAction(s, At(90.0, 10.0), 0, &d);
  EXPECT_EQ(d.target_track_deg, 75.0);
  EXPECT_FALSE(d.target_speed_mps.has_value());
}

std::vector<ActionSpec> PaperPlus(ActionSpec extra) {
  std::vector<ActionSpec> specs = ActionSet::Paper().specs();
  specs.push_back(std::move(extra));
  return specs;
}

TEST(ActionSetTest, ValidateNamesTheBadAction) {
  EXPECT_EQ(ActionSet::Validate(ActionSet::Paper().specs()), "");
  EXPECT_NE(ActionSet::Validate({}).find("0 actions"), std::string::npos);
  std::vector<ActionSpec> swapped = ActionSet::Paper().specs();
  std::swap(swapped[0], swapped[2]);
  EXPECT_NE(ActionSet::Validate(swapped).find("action_specs[0] \"RIGHT\""), std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"UP", 0.0, 0.0, 9.0}))
                .find("action_specs[3] \"UP\": vertical_speed_mps=9"),
            std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"BIG", 120.0, 0.0, 0.0})).find("track_change_deg=120"),
            std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"FAST", 0.0, 99.0, 0.0})).find("speed_change_mps=99"),
            std::string::npos);
  EXPECT_NE(
      ActionSet::Validate(PaperPlus({"NAN", std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}))
          .find("track_change_deg"),
      std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"left", 30.0, 0.0, 0.0})).find("name"),
            std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"LEFT", 30.0, 0.0, 0.0})).find("repeats"),
            std::string::npos);
  EXPECT_NE(ActionSet::Validate(PaperPlus({"HOLD", 0.0, 0.0, 0.0})).find("does the same"),
            std::string::npos);
  std::vector<ActionSpec> many = ActionSet::Paper().specs();
  for (int a = 0; a < kMaxActions; ++a) {
    ActionSpec extra;
    extra.name = std::string(1, static_cast<char>('A' + a));
    extra.track_change_deg = a + 20.0;
    many.push_back(extra);
  }
  EXPECT_NE(ActionSet::Validate(many).find("expected 3 to 8"), std::string::npos);
  EXPECT_THROW(ActionSet(PaperPlus({"UP", 0.0, 0.0, 9.0})), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
