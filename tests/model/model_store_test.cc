// The model directory: writer and loader round trip, and every way a version on disk can be
// wrong is refused with a status that names the file and the problem.
#include "model/model_store.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <functional>

#include "core/action_set.h"
#include "model/model_writer.h"
#include "model/sha256.h"
#include "model/weights_file.h"

namespace uavcr::model {
namespace {

namespace fs = std::filesystem;

DgnConfig TinyConfig(FeatureSet set = FeatureSet::kRelative) {
  DgnConfig c;
  c.obs_dim = FeatureDim(set);
  c.encoder_hidden_dim = 8;
  c.hidden_dim = 8;
  c.heads = 2;
  c.head_dim = 4;
  c.relation_layers = 2;
  return c;
}

uavcr::v1::ModelInfo TinyInfo(int64_t version = 1) {
  uavcr::v1::ModelInfo info;
  info.set_name("dgn");
  info.set_version(version);
  *info.mutable_architecture() = ArchitectureFromDgnConfig(TinyConfig());
  info.set_feature_set("relative");
  info.set_radius_m(240.0);
  info.set_half_height_m(15.0);
  info.set_lookahead_s(8.0);
  info.mutable_training()->set_seed(7);
  info.mutable_training()->set_git_revision("abc123");
  auto* stage = info.mutable_training()->add_curriculum();
  stage->set_agents(3);
  stage->set_episodes(10000);
  info.set_description("tiny test model");
  return info;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void WriteAll(const fs::path& p, std::string_view s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
}

class ModelStoreTest : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(testing::TempDir()) /
            ("uavcr_models_" + std::to_string(::getpid()) + "_" +
             testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    tensors_ = RandomDgnTensors(TinyConfig(), 99);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path WriteGood(int64_t version = 1) {
    auto dir = WriteModelVersion(root_, TinyInfo(version), tensors_);
    EXPECT_TRUE(dir.ok()) << dir.status();
    return dir.ok() ? *dir : fs::path();
  }

  // Rewrites model.json of `dir` after `edit`, keeping it otherwise valid JSON.
  template <typename Edit>
  void EditInfo(const fs::path& dir, Edit edit) {
    auto info = ReadModelInfo(dir);
    ASSERT_TRUE(info.ok()) << info.status();
    edit(&*info);
    WriteAll(dir / "model.json", *ModelInfoToJson(*info));
  }

  // Replaces the weights and records their size and checksum, so only the content is wrong.
  void ReplaceWeights(const fs::path& dir, const std::string& bytes) {
    WriteAll(dir / "weights.bin", bytes);
    EditInfo(dir, [&](uavcr::v1::ModelInfo* info) {
      info->set_weights_sha256(Sha256Hex(bytes));
      info->set_weights_bytes(static_cast<int64_t>(bytes.size()));
    });
  }

  void ExpectRefused(const fs::path& dir, absl::StatusCode code, const std::string& file,
                     const std::string& text) {
    const auto model = LoadModel(dir);
    ASSERT_FALSE(model.ok()) << "loaded, expected: " << text;
    EXPECT_EQ(model.status().code(), code) << model.status();
    EXPECT_NE(model.status().message().find(file), std::string::npos) << model.status();
    EXPECT_NE(model.status().message().find(text), std::string::npos) << model.status();
  }

  fs::path root_;
  NamedTensors tensors_;
};

TEST(Sha256Test, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(ArchitectureTest, ConfigRoundTrip) {
  DgnConfig c = TinyConfig();
  c.encoder_hidden_dim = 0;
  c.relation_layers = 3;
  const DgnConfig back = DgnConfigFromArchitecture(ArchitectureFromDgnConfig(c));
  EXPECT_EQ(DgnTensorShapes(back), DgnTensorShapes(c));
  EXPECT_EQ(back.num_actions, kNumActions);
}

TEST_F(ModelStoreTest, WriteThenLoadRoundTripsEverything) {
  const fs::path dir = WriteGood();
  EXPECT_EQ(dir, root_ / "dgn" / "1");
  const auto model = LoadModel(dir);
  ASSERT_TRUE(model.ok()) << model.status();
  // The loaded info is model.json exactly, with the writer's fields filled in.
  const auto on_disk = ReadModelInfo(dir);
  ASSERT_TRUE(on_disk.ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(model->info, *on_disk));
  uavcr::v1::ModelInfo expected = TinyInfo();
  EXPECT_EQ(model->info.kind(), "dgn");
  EXPECT_EQ(model->info.actions_size(), 3);
  EXPECT_EQ(model->info.actions(0), "LEFT");
  EXPECT_EQ(model->info.actions(2), "RIGHT");
  EXPECT_EQ(model->info.weights_file(), "weights.bin");
  EXPECT_EQ(model->info.weights_bytes(), static_cast<int64_t>(fs::file_size(dir / "weights.bin")));
  EXPECT_EQ(model->info.weights_sha256(), Sha256Hex(ReadAll(dir / "weights.bin")));
  EXPECT_EQ(model->info.golden_size(), 3);
  EXPECT_EQ(model->info.golden(2).agents(), 5);
  EXPECT_EQ(model->info.training().curriculum(0).episodes(), 10000);
  EXPECT_EQ(model->info.training().git_revision(), "abc123");
  EXPECT_EQ(model->info.description(), expected.description());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(model->info.architecture(),
                                                                 expected.architecture()));
  // Tensors bit for bit.
  ASSERT_NE(model->net, nullptr);
  ASSERT_EQ(model->net->tensors().size(), tensors_.size());
  for (const auto& [name, m] : tensors_) {
    const FeatureMatrix& got = model->net->tensors().at(name);
    ASSERT_EQ(got.size(), m.size()) << name;
    EXPECT_EQ(std::memcmp(got.data(), m.data(), sizeof(float) * m.size()), 0) << name;
  }
  EXPECT_EQ(model->feature_set, FeatureSet::kRelative);
  EXPECT_EQ(model->separation.radius_m, 240.0);
  EXPECT_EQ(model->separation.half_height_m, 15.0);
  EXPECT_EQ(model->separation.lookahead_s, 8.0);
  ASSERT_NE(model->policy, nullptr);
  EXPECT_EQ(model->policy->Name(), "dgn");
  // Writing the same again gives the same bytes (deterministic goldens and weights).
  const fs::path other = root_ / "copy";
  auto info = TinyInfo();
  ASSERT_TRUE(WriteModelVersion(other, info, tensors_).ok());
  EXPECT_EQ(ReadAll(other / "dgn" / "1" / "weights.bin"), ReadAll(dir / "weights.bin"));
  EXPECT_EQ(ReadAll(other / "dgn" / "1" / "model.json"), ReadAll(dir / "model.json"));
}

TEST_F(ModelStoreTest, GivenGoldenInputsGetTheirQValuesRecomputed) {
  auto info = TinyInfo();
  auto* golden = info.add_golden();
  golden->set_agents(2);
  for (int i = 0; i < 2 * TinyConfig().obs_dim; ++i) golden->add_observations(0.01f * i);
  for (float a : {1.0f, 1.0f, 1.0f, 1.0f}) golden->add_adjacency(a);
  golden->add_q_values(123.0f);  // stale, replaced
  const auto dir = WriteModelVersion(root_, info, tensors_);
  ASSERT_TRUE(dir.ok()) << dir.status();
  const auto model = LoadModel(*dir);
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_EQ(model->info.golden_size(), 1);
  EXPECT_EQ(model->info.golden(0).q_values_size(), 2 * kNumActions);
}

TEST_F(ModelStoreTest, WriterRefusesExistingVersionsUnlessOverwriting) {
  WriteGood(1);
  const auto again = WriteModelVersion(root_, TinyInfo(1), tensors_);
  EXPECT_EQ(again.status().code(), absl::StatusCode::kAlreadyExists);
  WriteModelOptions overwrite;
  overwrite.overwrite = true;
  NamedTensors other = RandomDgnTensors(TinyConfig(), 100);
  const auto replaced = WriteModelVersion(root_, TinyInfo(1), other, overwrite);
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  const auto model = LoadModel(*replaced);
  ASSERT_TRUE(model.ok());
  EXPECT_EQ(model->net->tensors().at("q_head.bias"), other.at("q_head.bias"));
  // No temporary directory left behind.
  for (const auto& entry : fs::directory_iterator(root_ / "dgn")) {
    EXPECT_EQ(entry.path().filename().string()[0] != '.', true) << entry.path();
  }
}

TEST_F(ModelStoreTest, WriterRefusesBadInfoAndTensors) {
  auto no_name = TinyInfo();
  no_name.set_name("");
  EXPECT_EQ(WriteModelVersion(root_, no_name, tensors_).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto slash = TinyInfo();
  slash.set_name("a/b");
  EXPECT_EQ(WriteModelVersion(root_, slash, tensors_).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteModelVersion(root_, TinyInfo(0), tensors_).status().code(),
            absl::StatusCode::kInvalidArgument);
  NamedTensors wrong = tensors_;
  wrong.erase("q_head.bias");
  const auto status = WriteModelVersion(root_, TinyInfo(), wrong).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("q_head.bias"), std::string::npos) << status;
  // What the loader would refuse is not published (here: a feature set of another size).
  auto paper = TinyInfo();
  paper.set_feature_set("paper");
  const auto refused = WriteModelVersion(root_, paper, tensors_).status();
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("obs_dim"), std::string::npos) << refused;
  EXPECT_TRUE(ScanModelRoot(root_).empty());
}

TEST_F(ModelStoreTest, NextFreeVersionFollowsTheLargestCompleteVersion) {
  EXPECT_EQ(NextFreeVersion(root_, "dgn"), 1);
  WriteGood(1);
  WriteGood(3);
  EXPECT_EQ(NextFreeVersion(root_, "dgn"), 4);
  fs::create_directories(root_ / "dgn" / "9");  // incomplete: not counted
  EXPECT_EQ(NextFreeVersion(root_, "dgn"), 4);
  EXPECT_EQ(NextFreeVersion(root_, "other"), 1);
}

TEST_F(ModelStoreTest, ScanIgnoresTemporaryAndIncompleteDirectories) {
  EXPECT_TRUE(ScanModelRoot(root_ / "missing").empty());
  const fs::path v2 = WriteGood(2);
  WriteGood(10);
  auto other = TinyInfo(1);
  other.set_name("alpha");
  ASSERT_TRUE(WriteModelVersion(root_, other, tensors_).ok());
  // Look-alikes: a writer's temporary copy, non-integer names, leading zero, missing files.
  fs::copy(v2, root_ / "dgn" / ".3.tmp-1234", fs::copy_options::recursive);
  fs::copy(v2, root_ / "dgn" / "03", fs::copy_options::recursive);
  fs::copy(v2, root_ / "dgn" / "4a", fs::copy_options::recursive);
  fs::copy(v2, root_ / "dgn" / "-5", fs::copy_options::recursive);
  fs::copy(v2, root_ / "dgn" / "6", fs::copy_options::recursive);
  fs::remove(root_ / "dgn" / "6" / "weights.bin");
  fs::copy(v2, root_ / "dgn" / "7", fs::copy_options::recursive);
  fs::remove(root_ / "dgn" / "7" / "model.json");
  fs::create_directories(root_ / ".hidden");
  fs::copy(v2, root_ / ".hidden" / "1", fs::copy_options::recursive);
  WriteAll(root_ / "dgn" / "8", "a file, not a directory");
  const auto refs = ScanModelRoot(root_);
  ASSERT_EQ(refs.size(), 3u);
  EXPECT_EQ(refs[0].name, "alpha");
  EXPECT_EQ(refs[0].version, 1);
  EXPECT_EQ(refs[1].name, "dgn");
  EXPECT_EQ(refs[1].version, 2);
  EXPECT_EQ(refs[1].dir, v2);
  EXPECT_EQ(refs[2].version, 10);  // numeric, not lexicographic order
  const auto versions = ScanModelVersions(root_, "dgn");
  ASSERT_EQ(versions.size(), 2u);
}

TEST_F(ModelStoreTest, MissingFilesAreNotFound) {
  const fs::path dir = WriteGood();
  fs::remove(dir / "weights.bin");
  ExpectRefused(dir, absl::StatusCode::kNotFound, "weights.bin", "no such file");
  fs::remove(dir / "model.json");
  ExpectRefused(dir, absl::StatusCode::kNotFound, "model.json", "no such file");
  ExpectRefused(root_ / "nowhere", absl::StatusCode::kNotFound, "model.json", "no such file");
}

TEST_F(ModelStoreTest, EveryTruncationOfTheWeightsIsRefused) {
  // The smallest model of the relative feature set and one golden case keep ~1,000 loads fast.
  DgnConfig micro = TinyConfig();
  micro.encoder_hidden_dim = 0;
  micro.hidden_dim = 2;
  micro.heads = 1;
  micro.head_dim = 2;
  micro.relation_layers = 1;
  auto info = TinyInfo();
  *info.mutable_architecture() = ArchitectureFromDgnConfig(micro);
  WriteModelOptions options;
  options.golden_agents = {2};
  const auto written = WriteModelVersion(root_, info, RandomDgnTensors(micro, 3), options);
  ASSERT_TRUE(written.ok()) << written.status();
  const fs::path dir = *written;
  const std::string bytes = ReadAll(dir / "weights.bin");
  const std::string json = ReadAll(dir / "model.json");
  ASSERT_GT(bytes.size(), 100u);
  for (size_t len = 0; len < bytes.size(); ++len) {
    WriteAll(dir / "weights.bin", std::string_view(bytes).substr(0, len));
    const auto model = LoadModel(dir);
    ASSERT_FALSE(model.ok()) << len;
    ASSERT_EQ(model.status().code(), absl::StatusCode::kDataLoss) << model.status();
  }
  // Also when model.json agrees with the truncated file: the parser catches it.
  for (size_t len :
       {size_t{0}, size_t{7}, size_t{12}, size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    WriteAll(dir / "model.json", json);
    ReplaceWeights(dir, bytes.substr(0, len));
    ExpectRefused(dir, absl::StatusCode::kDataLoss, "weights.bin", "");
  }
}

TEST_F(ModelStoreTest, AFlippedByteFailsTheChecksum) {
  const fs::path dir = WriteGood();
  std::string bytes = ReadAll(dir / "weights.bin");
  bytes[bytes.size() / 2] ^= 0x10;
  WriteAll(dir / "weights.bin", bytes);
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "weights.bin", "SHA-256");
}

TEST_F(ModelStoreTest, WrongShapesAreRefused) {
  const fs::path dir = WriteGood();
  DgnConfig bigger = TinyConfig();
  bigger.hidden_dim = 9;
  ReplaceWeights(dir, *SerializeWeights(RandomDgnTensors(bigger, 1)));
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "weights.bin", "expected");
}

TEST_F(ModelStoreTest, WrongOrUnknownFeatureSetIsRefused) {
  const fs::path dir = WriteGood();
  EditInfo(dir, [](uavcr::v1::ModelInfo* i) { i->set_feature_set("paper"); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", "obs_dim");
  EditInfo(dir, [](uavcr::v1::ModelInfo* i) { i->set_feature_set("bogus"); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", "\"bogus\"");
}

TEST_F(ModelStoreTest, GoldenMismatchIsRefused) {
  const fs::path dir = WriteGood();
  EditInfo(dir, [](uavcr::v1::ModelInfo* i) {
    auto* q = i->mutable_golden(1)->mutable_q_values();
    q->Set(4, q->Get(4) + 0.001f);
  });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", "golden[1]");
  EditInfo(dir, [](uavcr::v1::ModelInfo* i) { i->mutable_golden(1)->mutable_q_values()->Clear(); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", "golden[1]");
  EditInfo(dir, [](uavcr::v1::ModelInfo* i) { i->clear_golden(); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", "no golden cases");
}

TEST_F(ModelStoreTest, GarbageJsonIsRefused) {
  const fs::path dir = WriteGood();
  for (const char* garbage :
       {"", "{", "not json", "[1, 2]", "{\"version\": \"x\"}", "{\"golden\": 5}", "\x01\x02\xff"}) {
    WriteAll(dir / "model.json", garbage);
    ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json",
                  "not a JSON uavcr.v1.ModelInfo");
  }
  // Unknown fields are tolerated (forward compatibility); the rest must still check out.
  const fs::path good = WriteGood(2);
  std::string json = ReadAll(good / "model.json");
  json.insert(1, "\"added_later\": {\"x\": 1},");
  WriteAll(good / "model.json", json);
  EXPECT_TRUE(LoadModel(good).ok());
}

TEST_F(ModelStoreTest, MismatchedMetadataIsRefused) {
  const fs::path dir = WriteGood();
  const std::string json = ReadAll(dir / "model.json");
  struct Case {
    std::function<void(uavcr::v1::ModelInfo*)> edit;
    absl::StatusCode code;
    const char* text;
  };
  const Case cases[] = {
      {[](auto* i) { i->set_kind("dqn"); }, absl::StatusCode::kInvalidArgument, "kind=\"dqn\""},
      {[](auto* i) { i->mutable_actions()->SwapElements(0, 2); },
       absl::StatusCode::kInvalidArgument, "actions=[RIGHT, NONE, LEFT]"},
      {[](auto* i) { i->add_actions("UP"); }, absl::StatusCode::kInvalidArgument, "actions="},
      {[](auto* i) { i->set_version(2); }, absl::StatusCode::kInvalidArgument,
       "version=2 but the directory is 1"},
      {[](auto* i) { i->clear_architecture(); }, absl::StatusCode::kInvalidArgument,
       "architecture is missing"},
      {[](auto* i) { i->mutable_architecture()->set_heads(0); }, absl::StatusCode::kInvalidArgument,
       "heads=0"},
      {[](auto* i) { i->mutable_architecture()->set_num_actions(4); },
       absl::StatusCode::kInvalidArgument, "num_actions=4"},
      {[](auto* i) { i->set_radius_m(0); }, absl::StatusCode::kInvalidArgument, "radius_m=0"},
      {[](auto* i) { i->set_lookahead_s(-1); }, absl::StatusCode::kInvalidArgument,
       "lookahead_s=-1"},
      {[](auto* i) { i->set_weights_file("../weights.bin"); }, absl::StatusCode::kInvalidArgument,
       "is not a file name"},
      {[](auto* i) { i->set_weights_sha256("ABC"); }, absl::StatusCode::kInvalidArgument,
       "64 lowercase hex"},
      {[](auto* i) { i->set_weights_bytes(i->weights_bytes() + 1); }, absl::StatusCode::kDataLoss,
       "weights_bytes="},
  };
  for (const Case& c : cases) {
    WriteAll(dir / "model.json", json);
    EditInfo(dir, c.edit);
    ExpectRefused(dir, c.code, "", c.text);
  }
  WriteAll(dir / "model.json", json);
  EXPECT_TRUE(LoadModel(dir).ok());
}

// Issue 13: the action set is recorded in model.json (action_specs).
TEST_F(ModelStoreTest, ActionSpecsRoundTripAndBuildThePolicysSet) {
  const ActionSet& climb = *ActionSet::Builtin("paper_climb");
  DgnConfig config = TinyConfig();
  config.num_actions = climb.size();
  uavcr::v1::ModelInfo info = TinyInfo();
  *info.mutable_architecture() = ArchitectureFromDgnConfig(config);
  SetActionSet(climb, &info);
  auto dir = WriteModelVersion(root_, info, RandomDgnTensors(config, 5));
  ASSERT_TRUE(dir.ok()) << dir.status();
  const auto model = LoadModel(*dir);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->actions, climb);
  EXPECT_EQ(model->policy->actions(), climb);
  ASSERT_EQ(model->info.action_specs_size(), 5);
  EXPECT_EQ(model->info.action_specs(3).name(), "CLIMB");
  EXPECT_EQ(model->info.action_specs(3).vertical_speed_mps(), kClimbRateMps);
  EXPECT_EQ(model->info.actions_size(), 5);
  EXPECT_EQ(model->info.actions(4), "DESCEND");
  // And through the JSON text itself.
  const std::string json = ReadAll(*dir / "model.json");
  EXPECT_NE(json.find("\"action_specs\""), std::string::npos) << json.substr(0, 400);
  EXPECT_NE(json.find("\"vertical_speed_mps\""), std::string::npos);
}

TEST_F(ModelStoreTest, ModelJsonWithoutActionSpecsReadsAsThePapersThreeActions) {
  const fs::path dir = WriteGood();
  const auto info = ReadModelInfo(dir);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->action_specs_size(), 0);
  const auto model = LoadModel(dir);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->actions, ActionSet::Paper());
  EXPECT_EQ(model->policy->actions().size(), 3);
  EXPECT_EQ(*ActionSetFromInfo(*info), ActionSet::Paper());
}

// Regression (acceptance): a model.json of seven outputs with its action_specs removed was
// refused as `actions=[...], expected [LEFT, NONE, RIGHT]` without saying why three.
TEST_F(ModelStoreTest, WithoutActionSpecsTheRefusalSaysTheyReadAsThePapersThree) {
  const ActionSet& seven = *ActionSet::Builtin("turns15_45_speed");
  ASSERT_EQ(seven.size(), 7);
  DgnConfig config = TinyConfig();
  config.num_actions = seven.size();
  uavcr::v1::ModelInfo info = TinyInfo();
  *info.mutable_architecture() = ArchitectureFromDgnConfig(config);
  SetActionSet(seven, &info);
  auto dir = WriteModelVersion(root_, info, RandomDgnTensors(config, 5));
  ASSERT_TRUE(dir.ok()) << dir.status();
  const std::string why =
      "(no action_specs: a model.json without them reads as the paper's three actions)";
  EditInfo(*dir, [](uavcr::v1::ModelInfo* i) { i->clear_action_specs(); });
  ExpectRefused(*dir, absl::StatusCode::kInvalidArgument, "model.json",
                "], expected [LEFT, NONE, RIGHT] " + why);
  // The names put right, the network's outputs are refused with the same reason.
  EditInfo(*dir, [](uavcr::v1::ModelInfo* i) {
    i->clear_actions();
    for (const char* name : {"LEFT", "NONE", "RIGHT"}) i->add_actions(name);
  });
  ExpectRefused(*dir, absl::StatusCode::kInvalidArgument, "model.json",
                "num_actions=7 but the action set has 3 actions " + why);
}

TEST_F(ModelStoreTest, ActionSpecsThatDoNotFitTheNetworkOrTheRulesAreRefused) {
  const fs::path dir = WriteGood();
  const std::string json = ReadAll(dir / "model.json");
  struct Case {
    std::function<void(uavcr::v1::ModelInfo*)> edit;
    const char* text;
  };
  const Case cases[] = {
      // Five actions on a three-output network.
      {[](auto* i) { SetActionSet(*ActionSet::Builtin("paper_speed"), i); },
       "num_actions=3 but the action set has 5 actions"},
      // Names that are not the specs'.
      {[](auto* i) {
         SetActionSet(ActionSet::Paper(), i);
         i->set_actions(2, "RIGHTISH");
       },
       "actions=[LEFT, NONE, RIGHTISH]"},
      // An unusable value, named with its action.
      {[](auto* i) {
         SetActionSet(ActionSet::Paper(), i);
         i->mutable_action_specs(2)->set_track_change_deg(30.0);
       },
       "action_specs[2] \"RIGHT\""},
      {[](auto* i) {
         SetActionSet(*ActionSet::Builtin("paper_climb"), i);
         i->mutable_action_specs(3)->set_vertical_speed_mps(40.0);
       },
       "vertical_speed_mps=40"},
  };
  for (const Case& c : cases) {
    WriteAll(dir / "model.json", json);
    EditInfo(dir, c.edit);
    ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "model.json", c.text);
  }
}

}  // namespace
}  // namespace uavcr::model
