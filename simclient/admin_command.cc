// `uavcr-sim admin`: the operator's client of the ModelAdmin service (status, list, load,
// activate, rollback), so that swapping and pinning models needs nothing beyond this
// project's binaries (Debian packages no grpcurl). Tables for people, --json for scripts
// (the response message in the JSON form every uavcr file uses).
#include <chrono>
#include <iostream>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "cli/flag_table.h"
#include "io/message_json.h"
#include "simclient/channels.h"
#include "simclient/commands.h"
#include "simclient/load_generator.h"
#include "uavcr/v1/admin_service.grpc.pb.h"

namespace uavcr::sim {
namespace {

constexpr char kUsageText[] =
    "usage: uavcr-sim admin status|list|load|activate|rollback [--admin HOST:PORT] "
    "[--admin-token-file F] [--json]\n"
    "  status                        the active version, swaps, refused loads, fallback\n"
    "  list                          every version the server knows, with its state\n"
    "  load --name N --version V     load and check a version (or --path DIR under the root)\n"
    "  activate --name N --version V serve that version, pinned (--version 0: follow the "
    "latest again)\n"
    "  rollback                      back to the version served before the last swap, pinned\n"
    "`uavcr-sim admin <action> --help` lists the flags.\n";

std::string StateName(v1::ModelState state) {
  std::string name = v1::ModelState_Name(state);
  constexpr std::string_view kPrefix = "MODEL_STATE_";
  if (name.rfind(kPrefix, 0) == 0) name = name.substr(kPrefix.size());
  return name;
}

std::string VersionLine(const v1::ModelVersionStatus& v) {
  const std::string id = absl::StrFormat("%s/%d", v.name(), v.version());
  std::string line = absl::StrCat(id, " ", StateName(v.state()));
  // The server gives the path relative to the model root: worth printing only off the
  // usual <name>/<version>.
  if (v.path() != id) absl::StrAppend(&line, " ", v.path());
  if (!v.info().feature_set().empty()) {
    absl::StrAppend(&line, absl::StrFormat("  (%s features, look-ahead %g s)",
                                           v.info().feature_set(), v.info().lookahead_s()));
  }
  if (!v.error().empty()) absl::StrAppend(&line, "\n    refused: ", v.error());
  return line;
}

std::string RootStateName(v1::ModelRootState state) {
  std::string name = v1::ModelRootState_Name(state);
  constexpr std::string_view kPrefix = "MODEL_ROOT_STATE_";
  if (name.rfind(kPrefix, 0) == 0) name = name.substr(kPrefix.size());
  return name;
}

// The model root's state, and what it means for what is served; "" from a server that does
// not say (UNSPECIFIED) or when it is OK.
std::string RootProblem(const v1::GetStatusResponse& s) {
  switch (s.model_root_state()) {
    case v1::MODEL_ROOT_STATE_UNSPECIFIED:
    case v1::MODEL_ROOT_STATE_OK:
      return "";
    case v1::MODEL_ROOT_STATE_NOT_CONFIGURED:
      return absl::StrCat("NOT_CONFIGURED: ", s.model_root_reason(), "; the fallback policy (",
                          s.fallback_policy(), ") answers");
    default:
      return absl::StrCat(RootStateName(s.model_root_state()), ": ", s.model_root_reason(), "; ",
                          s.has_active()
                              ? "no new version can be loaded, the active one keeps serving"
                              : absl::StrCat("no model can be loaded, the fallback policy (",
                                             s.fallback_policy(), ") answers"));
  }
}

void PrintStatus(const v1::GetStatusResponse& s, std::ostream& out) {
  out << "active:           "
      << (s.has_active() ? VersionLine(s.active()) : std::string("none (fallback serves)")) << "\n";
  if (s.has_active()) out << absl::StrFormat("active for:       %.1f s\n", s.active_for_s());
  out << "following latest: " << (s.following_latest() ? "yes" : "no (pinned)") << "\n"
      << "serving:          " << (s.serving() ? "yes" : "no") << "\n"
      << "fallback policy:  " << s.fallback_policy() << "\n"
      << "swaps:            " << s.swaps_total() << "\n"
      << "refused loads:    " << s.refused_loads_total() << "\n"
      << "model root:       " << s.model_root() << "\n";
  if (const std::string problem = RootProblem(s); !problem.empty()) {
    out << "WARNING:          model root " << problem << "\n";
  }
  out << "server:           " << s.server_version()
      << absl::StrFormat(", up %.1f s\n", s.uptime_s());
}

void PrintList(const v1::ListModelsResponse& list, std::ostream& out) {
  out << absl::StrFormat("%-16s %8s  %-9s %s\n", "name", "version", "state", "path");
  for (const v1::ModelVersionStatus& v : list.versions()) {
    out << absl::StrFormat("%-16s %8d  %-9s %s\n", v.name(), v.version(), StateName(v.state()),
                           v.path());
    if (!v.error().empty()) out << "    refused: " << v.error() << "\n";
  }
  if (list.versions_size() == 0) out << "(no versions)\n";
}

struct AdminOptions {
  std::string action;  // status, list, load, activate, rollback
  std::string admin = "127.0.0.1:50052";
  std::string admin_token_file;
  absl::Duration timeout = absl::Seconds(60);
  absl::Duration connect_timeout = absl::Seconds(5);
  bool json = false;
  std::string name;     // load, activate
  int64_t version = 0;  // load, activate
  std::string path;     // load
  ChannelOptions tls;
};

absl::Status CheckAdmin(const cli::ParseContext&, AdminOptions& o) {
  if (o.timeout <= absl::ZeroDuration()) return absl::InvalidArgumentError("--timeout must be > 0");
  if (o.action == "load" && o.path.empty() && (o.name.empty() || o.version <= 0)) {
    return absl::InvalidArgumentError("give --name and --version > 0, or --path");
  }
  if (o.action == "activate" && o.version > 0 && o.name.empty()) {
    return absl::InvalidArgumentError("--name is required with --version > 0");
  }
  return absl::OkStatus();
}

// One table per action (load and activate take more flags); all share UAVCR_SIM_ADMIN_*.
cli::FlagTable<AdminOptions> AdminFlags(const std::string& action) {
  AdminOptions defaults;
  defaults.action = action;
  cli::FlagTable<AdminOptions> t("uavcr-sim admin " + action, kUsageText, "UAVCR_SIM_ADMIN_",
                                 defaults);
  t.String("admin", "HOST:PORT", "the ModelAdmin service", &AdminOptions::admin)
      .String("admin-token-file", "FILE", "file holding the admin bearer token",
              &AdminOptions::admin_token_file)
      .Duration("timeout", "deadline of the call (loading a version may take a while)",
                &AdminOptions::timeout)
      .Duration("connect-timeout", "how long to wait for the connection",
                &AdminOptions::connect_timeout)
      .Switch("json", "print the response as JSON instead of a table", &AdminOptions::json);
  if (action == "load" || action == "activate") {
    t.String("name", "NAME", "model name", &AdminOptions::name)
        .Int("version", "V", "model version", &AdminOptions::version, {.lo = 0});
  }
  if (action == "load") {
    t.String("path", "DIR", "version directory, relative to the model root", &AdminOptions::path);
  }
  AddTlsFlags(t, &AdminOptions::tls);
  t.Finally(CheckAdmin);
  return t;
}

int RunAdmin(const AdminOptions& o, std::ostream& out, std::ostream& err) {
  const std::string command = "uavcr-sim admin " + o.action;
  auto fail = [&](const absl::Status& s) {
    err << command << ": " << s.message() << "\n";
    return cli::kExitFailed;
  };
  std::string token;
  if (!o.admin_token_file.empty()) {
    auto t = ReadToken(o.admin_token_file);
    if (!t.ok()) return fail(t.status());
    token = *t;
  }
  auto channel = MakeChannel(o.admin, o.tls);
  if (!channel.ok()) return fail(channel.status());
  // Connect first, so that a wrong port or a TLS mismatch fails in seconds with the target
  // named, not after the call's deadline.
  if (auto s = WaitConnected({*channel}, o.admin, absl::ToDoubleSeconds(o.connect_timeout));
      !s.ok()) {
    return fail(s);
  }
  auto stub = v1::ModelAdmin::NewStub(*channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + absl::ToChronoNanoseconds(o.timeout));
  if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);

  grpc::Status status;
  if (o.action == "status") {
    v1::GetStatusResponse r;
    status = stub->GetStatus(&context, v1::GetStatusRequest(), &r);
    if (status.ok() && o.json) out << io::MessageToJson(r) << "\n";
    if (status.ok() && !o.json) PrintStatus(r, out);
  } else if (o.action == "list") {
    v1::ListModelsResponse r;
    status = stub->ListModels(&context, v1::ListModelsRequest(), &r);
    if (status.ok() && o.json) out << io::MessageToJson(r) << "\n";
    if (status.ok() && !o.json) PrintList(r, out);
  } else if (o.action == "load") {
    v1::LoadModelRequest request;
    request.set_name(o.name);
    request.set_version(o.version);
    request.set_path(o.path);
    v1::LoadModelResponse r;
    status = stub->LoadModel(&context, request, &r);
    if (status.ok()) {
      out << (o.json ? io::MessageToJson(r) : "loaded " + VersionLine(r.status())) << "\n";
    }
  } else if (o.action == "activate") {
    v1::ActivateModelRequest request;
    request.set_name(o.name);
    request.set_version(o.version);
    v1::ActivateModelResponse r;
    status = stub->ActivateModel(&context, request, &r);
    if (status.ok()) {
      if (o.json) {
        out << io::MessageToJson(r) << "\n";
      } else {
        out << "active " << VersionLine(r.active()) << "\n";
        if (r.has_previous()) out << "previous " << VersionLine(r.previous()) << "\n";
        out << (o.version == 0 ? "following the latest version\n"
                               : "pinned: `activate --version 0` follows the latest again\n");
      }
    }
  } else {
    v1::RollbackResponse r;
    status = stub->Rollback(&context, v1::RollbackRequest(), &r);
    if (status.ok()) {
      out << (o.json ? io::MessageToJson(r)
                     : "active " + VersionLine(r.active()) +
                           "\npinned: `activate --version 0` follows the latest again")
          << "\n";
    }
  }
  if (!status.ok()) {
    err << command << ": " << StatusCodeName(status.error_code()) << ": " << status.error_message()
        << " (" << o.admin << ")\n";
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

}  // namespace

int AdminCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  const std::string action = argc >= 2 ? argv[1] : "";
  if (action == "--help" || action == "-h" || action == "help") {
    out << kUsageText;
    return cli::kExitOk;
  }
  if (action != "status" && action != "list" && action != "load" && action != "activate" &&
      action != "rollback") {
    err << (action.empty() ? std::string("uavcr-sim admin: no action given\n")
                           : absl::StrCat("uavcr-sim admin: unknown action \"", action, "\"\n"))
        << kUsageText;
    return cli::kExitUsage;
  }
  return cli::Main(AdminFlags(action), argc, argv, 2, out, err, RunAdmin);
}

}  // namespace uavcr::sim
