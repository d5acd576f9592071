// uavcr-model: lists and validates model directories with the same loader the service uses.
//
//   uavcr-model list ROOT     complete versions under ROOT, one "name version dir" a line
//   uavcr-model check DIR...  loads each version directory; exit 1 if any is refused
//   uavcr-model info DIR      model.json of a version (after validation) as JSON
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/dispatch.h"
#include "cli/flag_table.h"
#include "model/model_store.h"

namespace uavcr::model {
namespace {

constexpr char kUsage[] =
    "uavcr-model: lists and validates model directories with the service's loader.\n"
    "\n"
    "usage: uavcr-model list ROOT\n"
    "       uavcr-model check VERSION_DIR...\n"
    "       uavcr-model info VERSION_DIR\n"
    "`uavcr-model <command> --help` describes a command.\n";

struct ModelToolOptions {
  std::vector<std::string> paths;
};

// A command of positional paths only: exactly one, or (`many`) one or more.
cli::FlagTable<ModelToolOptions> PathsTable(const std::string& command, const std::string& about,
                                            const std::string& placeholder, bool many) {
  cli::FlagTable<ModelToolOptions> t("uavcr-model " + command, about);
  t.Positionals(placeholder, many ? "one or more model version directories" : "one directory",
                &ModelToolOptions::paths)
      .Finally([placeholder, many](const cli::ParseContext&, ModelToolOptions& o) {
        if (o.paths.empty() || (!many && o.paths.size() > 1)) {
          return absl::InvalidArgumentError(
              absl::StrCat("want ", many ? "one or more " : "exactly one ", placeholder));
        }
        return absl::OkStatus();
      });
  return t;
}

int RunList(const ModelToolOptions& o, std::ostream& out, std::ostream&) {
  for (const auto& ref : ScanModelRoot(o.paths.front())) {
    out << absl::StrFormat("%s %d %s\n", ref.name, ref.version, ref.dir.string());
  }
  return cli::kExitOk;
}

int RunCheck(const ModelToolOptions& o, std::ostream& out, std::ostream&) {
  int failures = 0;
  for (const std::string& dir : o.paths) {
    const auto model = LoadModel(dir);
    if (model.ok()) {
      out << absl::StrFormat("OK %s: %s v%d, feature_set %s, %d golden cases reproduced\n", dir,
                             model->info.name(), model->info.version(), model->info.feature_set(),
                             model->info.golden_size());
    } else {
      ++failures;
      out << "REFUSED " << dir << ": " << model.status().ToString() << "\n";
    }
  }
  return failures == 0 ? cli::kExitOk : cli::kExitFailed;
}

int RunInfo(const ModelToolOptions& o, std::ostream& out, std::ostream& err) {
  const auto model = LoadModel(o.paths.front());
  if (!model.ok()) {
    err << model.status().ToString() << "\n";
    return cli::kExitFailed;
  }
  // The action set it is read as: a model.json without action_specs (versions 1-4) shows
  // the paper's three it stands for, not an empty list.
  uavcr::v1::ModelInfo info = model->info;
  if (info.action_specs().empty()) SetActionSet(model->actions, &info);
  const auto json = ModelInfoToJson(info);
  if (!json.ok()) {
    err << json.status().ToString() << "\n";
    return cli::kExitFailed;
  }
  out << *json << "\n";
  return cli::kExitOk;
}

int ModelMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  static const auto* list = new cli::FlagTable<ModelToolOptions>(PathsTable(
      "list",
      "uavcr-model list: the complete versions under ROOT, one \"name version dir\" a line.",
      "ROOT", false));
  static const auto* check = new cli::FlagTable<ModelToolOptions>(PathsTable(
      "check",
      "uavcr-model check: loads each version directory as the service would; exit 1 if any is "
      "refused.",
      "VERSION_DIR...", true));
  static const auto* info = new cli::FlagTable<ModelToolOptions>(
      PathsTable("info",
                 "uavcr-model info: model.json of a version (after validation) as JSON, its "
                 "action_specs as read (the paper's three where model.json has none).",
                 "VERSION_DIR", false));
  auto command = [](const cli::FlagTable<ModelToolOptions>* table, auto run) -> cli::CommandFn {
    return [table, run](int c, const char* const* v, std::ostream& out, std::ostream& err) {
      return cli::Main(*table, c, v, 1, out, err, run);
    };
  };
  return cli::Dispatch("uavcr-model", kUsage,
                       {{"list", command(list, RunList)},
                        {"check", command(check, RunCheck)},
                        {"info", command(info, RunInfo)}},
                       argc, argv, out, err);
}

}  // namespace
}  // namespace uavcr::model

int main(int argc, char** argv) {
  return uavcr::model::ModelMain(argc, argv, std::cout, std::cerr);
}
