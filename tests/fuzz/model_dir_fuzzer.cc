// Fuzzes the model loader (LoadModel of model/model_store.h) on a version directory made
// from the input: the bytes before the first weights-file magic ("UAVCRW01") are model.json,
// the rest is weights.bin, so a seed is simply the two files concatenated. LoadModel must
// refuse anything wrong with a status that names the file, never crash. A model it accepts
// must serve: its policy decides a small conflict for every UAV.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/conflict_graph.h"
#include "model/model_store.h"
#include "model/weights_file.h"
#include "core/traffic.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

namespace fs = std::filesystem;

// One scratch version directory per process, rewritten for every input.
const fs::path& ScratchVersionDir() {
  static const fs::path* dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "uavcr-fuzz-model-XXXXXX").string();
    const char* made = mkdtemp(tmpl.data());
    UAVCR_FUZZ_CHECK(made != nullptr, "mkdtemp failed");
    auto* version = new fs::path(fs::path(made) / "dgn" / "1");
    fs::create_directories(*version);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(ScratchVersionDir().parent_path().parent_path(), ec);
    });
    return version;
  }();
  return *dir;
}

void WriteFile(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  UAVCR_FUZZ_CHECK(out.good(), "cannot write %s", path.c_str());
}

// Two UAVs head-on 300 m apart at 10 m/s each (LoS in 3 s) plus one far away: one conflict.
uavcr::Traffic HeadOn() {
  uavcr::Traffic t;
  t.origin = {41.4, 2.15, 0.0};
  t.uavs.push_back({"a", 0.0, 0.0, 100.0, 90.0, 10.0, 0.0, 90.0, true});
  t.uavs.push_back({"b", 300.0, 0.0, 100.0, 270.0, 10.0, 0.0, 270.0, true});
  t.uavs.push_back({"c", 0.0, 20000.0, 100.0, 0.0, 10.0, 0.0, 0.0, true});
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavcr::model;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const size_t split = std::min(bytes.find(kWeightsMagic), bytes.size());
  const fs::path& dir = ScratchVersionDir();
  WriteFile(dir / kModelInfoFileName, bytes.substr(0, split));
  WriteFile(dir / kDefaultWeightsFileName, bytes.substr(split));

  absl::StatusOr<LoadedModel> model = LoadModel(dir);
  if (!model.ok()) {
    const std::string message(model.status().message());
    UAVCR_FUZZ_CHECK(message.find(dir.string()) != std::string::npos,
                     "refusal does not name the file: %s", message.c_str());
    return 0;
  }
  UAVCR_FUZZ_CHECK(model->policy != nullptr && model->net != nullptr, "loaded without a policy");
  const uavcr::Traffic traffic = HeadOn();
  const uavcr::ConflictGraph graph = uavcr::BuildConflictGraph(traffic, model->separation);
  const uavcr::Decision decision = model->policy->Decide(graph, traffic);
  UAVCR_FUZZ_CHECK(decision.uavs.size() == traffic.uavs.size(), "%zu decisions for %zu UAVs",
                   decision.uavs.size(), traffic.uavs.size());
  return 0;
}
