// The curriculum grammar of trainer/curriculum.h: mixed stages, the original form unchanged,
// round trips, and errors that say what is wrong with which stage.
#include "trainer/curriculum.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace uavcr::trainer {
namespace {

TEST(CurriculumGrammar, ParsesAMixedStage) {
  auto stages = ParseCurriculum("3:100,2-10:5000:nc-share=0.3:city=0.5:density=6");
  ASSERT_TRUE(stages.ok()) << stages.status();
  ASSERT_EQ(stages->size(), 2u);
  EXPECT_FALSE((*stages)[0].Mixed());
  const Stage& s = (*stages)[1];
  EXPECT_TRUE(s.Mixed());
  EXPECT_EQ(s.agents, 2);
  EXPECT_EQ(s.agents_max, 10);
  EXPECT_EQ(s.episodes, 5000);
  EXPECT_EQ(s.non_cooperative, 0);
  EXPECT_EQ(s.non_cooperative_share, 0.3);
  EXPECT_EQ(s.city_share, 0.5);
  EXPECT_EQ(s.density_per_km2, 6.0);
}

TEST(CurriculumGrammar, TheOriginalFormMeansWhatItAlwaysMeant) {
  auto stages = ParseCurriculum("4:8000:1");
  ASSERT_TRUE(stages.ok()) << stages.status();
  const Stage& s = (*stages)[0];
  EXPECT_EQ(s.agents, 4);
  EXPECT_EQ(s.agents_max, 4);
  EXPECT_EQ(s.non_cooperative, 1);
  EXPECT_FALSE(s.Mixed());
  // By name, the same stage; printed in the original form.
  auto named = ParseCurriculum("4:8000:nc=1");
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_EQ((*named)[0], s);
  EXPECT_EQ(CurriculumToString(*named), "4:8000:1");
}

TEST(CurriculumGrammar, FieldsComeInAnyOrder) {
  auto a = ParseCurriculum("2-6:10:city=1:nc=1");
  auto b = ParseCurriculum("2-6:10:nc=1:city=1");
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(*a, *b);
}

TEST(CurriculumGrammar, PrintingAndParsingAgain) {
  for (const char* text : {"3:10000,4:10000", "4:8000:1", "2-10:5000:nc-share=0.3:city=0.5",
                           "5-7:20:2:city=0.25:density=7.5", "2-10:1:nc-share=0.123456789",
                           "3:10,3-3:20", "6:100:city=1"}) {
    auto stages = ParseCurriculum(text);
    ASSERT_TRUE(stages.ok()) << text << ": " << stages.status();
    const std::string printed = CurriculumToString(*stages);
    auto again = ParseCurriculum(printed);
    ASSERT_TRUE(again.ok()) << printed << ": " << again.status();
    EXPECT_EQ(*again, *stages) << text << " -> " << printed;
  }
  // A range of one is no range: printed as the fixed count.
  EXPECT_EQ(CurriculumToString(*ParseCurriculum("3-3:20")), "3:20");
  EXPECT_EQ(CurriculumToString(*ParseCurriculum("2-10:5000:city=0.5:nc-share=0.3")),
            "2-10:5000:nc-share=0.3:city=0.5");
}

TEST(CurriculumGrammar, AFileHoldsMixedStages) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("uavcr_curriculum_grammar_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << "# agents episodes fields\n3 50\n2-10 60 nc-share=0.3 city=0.5\n"
                         "4:70:1  # the colon form too\n";
  auto stages = CurriculumFromArg(path.string());
  ASSERT_TRUE(stages.ok()) << stages.status();
  EXPECT_EQ(CurriculumToString(*stages), "3:50,2-10:60:nc-share=0.3:city=0.5,4:70:1");
  std::ofstream(path) << "3 50\n2-10 60 city=2\n";
  auto bad = CurriculumFromArg(path.string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(path.string() + ":2"), std::string::npos) << bad.status();
  std::filesystem::remove(path);
}

// Regression (acceptance): `--curriculum ./nonexist.txt` said `curriculum stage 0
// "./nonexist.txt": expected agents:episodes[:field]...`.
TEST(CurriculumGrammar, AMissingFileIsNamedAsOne) {
  for (const char* path : {"./nonexist.txt", "runs/stages", "nonexist.txt", "stages.cfg",
                           "3:10.txt", "/no/such/dir/c"}) {
    auto stages = CurriculumFromArg(path);
    ASSERT_FALSE(stages.ok()) << path;
    EXPECT_TRUE(absl::IsNotFound(stages.status())) << stages.status();
    EXPECT_EQ(stages.status().message(), std::string(path) + ": no such file") << path;
  }
  // No ':' at all is no stage list either; the message says what one looks like.
  auto bare = CurriculumFromArg("3");
  ASSERT_FALSE(bare.ok());
  EXPECT_EQ(bare.status().message(),
            "3: no such file (nor a stage list: AGENTS:EPISODES[:FIELD]...)");
  // A directory is no curriculum file.
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(CurriculumFromArg(dir).status().message(), dir + ": not a regular file");
  // Stage lists keep their own messages, fields with a decimal point included.
  EXPECT_TRUE(CurriculumFromArg("3:10:city=0.5").ok());
  EXPECT_TRUE(CurriculumFromArg("2-10:50:nc-share=0.3:city=0.5:density=7.5").ok());
  auto list = CurriculumFromArg("3:10,4");
  ASSERT_FALSE(list.ok());
  EXPECT_NE(list.status().message().find("curriculum stage 1 \"4\": expected agents:episodes"),
            std::string::npos)
      << list.status();
}

// Regression (acceptance): "3:100,", ",3:100" and "3:20,,4:20" ran without their empty stage.
TEST(CurriculumGrammar, AnEmptyStageIsRefusedWithItsPosition) {
  struct Case {
    const char* text;
    int position;
  };
  for (const Case& c : {Case{"3:100,", 1}, Case{",3:100", 0}, Case{"3:20,,4:20", 1},
                        Case{"3:20, ,4:20", 1}, Case{"3:20,4:20,,", 2}}) {
    auto stages = ParseCurriculum(c.text);
    ASSERT_FALSE(stages.ok()) << c.text;
    EXPECT_EQ(stages.status().message(),
              absl::StrCat("curriculum stage ", c.position, " of \"", c.text,
                           "\" is empty (a comma at an end, or two in a row)"));
    EXPECT_FALSE(CurriculumFromArg(c.text).ok()) << c.text;
  }
  EXPECT_EQ(ParseCurriculum("").status().message(), "curriculum \"\" has no stage");
  EXPECT_EQ(ParseCurriculum(" ").status().message(), "curriculum \" \" has no stage");
  // Blanks around a stage are no empty stage.
  auto spaced = ParseCurriculum(" 3:20 , 4:20 ");
  ASSERT_TRUE(spaced.ok()) << spaced.status();
  EXPECT_EQ(CurriculumToString(*spaced), "3:20,4:20");
}

struct BadStage {
  const char* text;
  const char* message;  // a part of the error
};

// One table, one test: every mistake is refused naming the stage and what is wrong with it.
TEST(CurriculumGrammar, ErrorsNameTheStageAndWhatIsWrong) {
  const BadStage cases[] = {
      {"1:100", "agents=1 is below 2"},
      {"1-4:100", "agents=1 is below 2"},
      {"5-3:100", "below its start"},
      {"2-x:100", "neither N nor LO-HI"},
      {"2-3-4:100", "neither N nor LO-HI"},
      {"3", "expected agents:episodes"},
      {"3:0", "episodes=0 must be positive"},
      {"3:x", "episodes \"x\" is not an integer"},
      {"3:10:3", "every episode needs a UAV that takes advice"},
      {"2-10:10:2", "must be in [0, 2)"},
      {"3:10:city=0.5:1", "goes right after the episodes"},
      {"3:10:nc=0.3", "a count is a whole number"},
      {"3:10:nc-share=1", "must be a share in [0, 1)"},
      {"3:10:nc-share=-0.1", "must be a share in [0, 1)"},
      {"3:10:city=1.5", "must be a share in [0, 1]"},
      {"3:10:city=0.5:density=0", "must be in (0, 8]"},
      {"3:10:city=0.5:density=9", "must be in (0, 8]"},
      {"3:10:density=5", "it needs city=P"},
      {"3:10:1:nc-share=0.2", "give one of them"},
      {"3:10:city=0.5:city=0.2", "city= is given twice"},
      {"3:10:speed=4", "unknown field \"speed=4\""},
  };
  for (const BadStage& c : cases) {
    auto stages = ParseCurriculum(std::string("3:10,") + c.text);
    ASSERT_FALSE(stages.ok()) << c.text;
    const std::string message(stages.status().message());
    EXPECT_NE(message.find(std::string("curriculum stage 1 \"") + c.text + "\""), std::string::npos)
        << message;
    EXPECT_NE(message.find(c.message), std::string::npos) << c.text << ": " << message;
  }
}

}  // namespace
}  // namespace uavcr::trainer
