// uavcr-model: lists and validates model directories with the same loader the service uses.
//
//   uavcr-model list ROOT     complete versions under ROOT, one "name version dir" a line
//   uavcr-model check DIR...  loads each version directory; exit 1 if any is refused
//   uavcr-model info DIR      model.json of a version (after validation) as JSON
#include <cstdio>
#include <string>
#include <string_view>

#include "model/model_store.h"

namespace {

int Usage(bool asked = false) {
  std::fprintf(asked ? stdout : stderr,
               "usage: uavcr-model list ROOT\n"
               "       uavcr-model check VERSION_DIR...\n"
               "       uavcr-model info VERSION_DIR\n");
  return asked ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h")) {
    return Usage(/*asked=*/true);
  }
  if (argc < 3) return Usage();
  const std::string_view command = argv[1];
  if (command == "list" && argc == 3) {
    for (const auto& ref : uavcr::model::ScanModelRoot(argv[2])) {
      std::printf("%s %lld %s\n", ref.name.c_str(), static_cast<long long>(ref.version),
                  ref.dir.string().c_str());
    }
    return 0;
  }
  if (command == "check") {
    int failures = 0;
    for (int i = 2; i < argc; ++i) {
      const auto model = uavcr::model::LoadModel(argv[i]);
      if (model.ok()) {
        std::printf("OK %s: %s v%lld, feature_set %s, %d golden cases reproduced\n", argv[i],
                    model->info.name().c_str(), static_cast<long long>(model->info.version()),
                    model->info.feature_set().c_str(), model->info.golden_size());
      } else {
        ++failures;
        std::printf("REFUSED %s: %s\n", argv[i], model.status().ToString().c_str());
      }
    }
    return failures == 0 ? 0 : 1;
  }
  if (command == "info" && argc == 3) {
    const auto model = uavcr::model::LoadModel(argv[2]);
    if (!model.ok()) {
      std::fprintf(stderr, "%s\n", model.status().ToString().c_str());
      return 1;
    }
    const auto json = uavcr::model::ModelInfoToJson(model->info);
    if (!json.ok()) {
      std::fprintf(stderr, "%s\n", json.status().ToString().c_str());
      return 1;
    }
    std::printf("%s\n", json->c_str());
    return 0;
  }
  return Usage();
}
