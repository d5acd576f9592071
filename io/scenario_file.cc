#include "io/scenario_file.h"

#include <cmath>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "io/field_check.h"
#include "io/message_json.h"
#include "io/route_check.h"
#include "io/text_file.h"
#include "io/uav_mapping.h"

namespace uavcr::io {
namespace {

std::string Where(const v1::Scenario& s) { return absl::StrCat("scenario \"", s.name(), "\""); }

}  // namespace

v1::Scenario ScenarioToProto(const Scenario& scenario) {
  v1::Scenario out;
  out.set_name(scenario.name);
  out.set_seed(scenario.seed);
  *out.mutable_origin() = GeoToProto(scenario.traffic.origin);
  const LocalFrame frame(scenario.traffic.origin);
  for (const UavState& uav : scenario.traffic.uavs) UavToProto(uav, frame, out.add_uavs());
  for (const IntendedConflict& c : scenario.intended) {
    v1::IntendedConflict* pc = out.add_intended();
    const int n = scenario.traffic.size();
    if (c.target >= 0 && c.target < n) pc->set_target_id(scenario.traffic.uavs[c.target].id);
    if (c.intruder >= 0 && c.intruder < n) {
      pc->set_intruder_id(scenario.traffic.uavs[c.intruder].id);
    }
    pc->set_conflict_angle_deg(c.conflict_angle_deg);
    pc->set_severity(c.severity);
    pc->set_cpa_m(c.cpa_m);
    pc->set_t_loss_s(c.t_loss_s);
  }
  return out;
}

absl::StatusOr<Scenario> ScenarioFromProto(const v1::Scenario& scenario) {
  const v1::GeoPoint& o = scenario.origin();
  if (!std::isfinite(o.latitude_deg()) || !std::isfinite(o.longitude_deg()) ||
      !std::isfinite(o.altitude_m()) || std::abs(o.latitude_deg()) > 90.0) {
    return absl::InvalidArgumentError(absl::StrCat(Where(scenario), ": origin (", o.latitude_deg(),
                                                   ", ", o.longitude_deg(), ", ", o.altitude_m(),
                                                   ") is not a WGS84 point"));
  }
  if (scenario.uavs_size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat(Where(scenario), ": no uavs"));
  }
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < scenario.uavs_size(); ++i) {
    const v1::UavState& u = scenario.uavs(i);
    const std::string where = absl::StrCat(Where(scenario), " uav[", i, "] \"", u.id(), "\": ");
    if (u.id().empty()) return absl::InvalidArgumentError(where + "id is empty");
    if (!index.emplace(u.id(), i).second) {
      return absl::InvalidArgumentError(where + "id repeats uav[" + std::to_string(index[u.id()]) +
                                        "]");
    }
    const std::pair<const char*, double> fields[] = {
        {"latitude_deg", u.latitude_deg()},
        {"longitude_deg", u.longitude_deg()},
        {"altitude_m", u.altitude_m()},
        {"track_deg", u.track_deg()},
        {"ground_speed_mps", u.ground_speed_mps()},
        {"vertical_speed_mps", u.vertical_speed_mps()},
        {"intended_track_deg", u.intended_track_deg()}};
    for (const auto& [name, value] : fields) {
      if (absl::Status st = CheckFinite(where, name, value); !st.ok()) return st;
    }
    if (absl::Status st =
            CheckRange(where, "latitude_deg", u.latitude_deg(), -90.0, 90.0, " degrees");
        !st.ok()) {
      return st;
    }
    if (absl::Status st =
            CheckRange(where, "longitude_deg", u.longitude_deg(), -180.0, 180.0, " degrees");
        !st.ok()) {
      return st;
    }
    if (u.ground_speed_mps() < 0.0) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "ground_speed_mps=", u.ground_speed_mps(), " is negative"));
    }
    if (absl::Status st = CheckRoute(u.route(), GeoFromProto(o)); !st.ok()) {
      return absl::Status(st.code(), absl::StrCat(where, st.message()));
    }
  }

  Scenario out;
  out.name = scenario.name();
  out.seed = scenario.seed();
  out.traffic.origin = GeoFromProto(scenario.origin());
  const LocalFrame frame(out.traffic.origin);
  for (const v1::UavState& u : scenario.uavs()) out.traffic.uavs.push_back(UavFromProto(u, frame));
  for (int k = 0; k < scenario.intended_size(); ++k) {
    const v1::IntendedConflict& c = scenario.intended(k);
    auto t = index.find(c.target_id());
    auto r = index.find(c.intruder_id());
    if (t == index.end() || r == index.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(Where(scenario), " intended[", k, "]: target_id \"", c.target_id(),
                       "\" / intruder_id \"", c.intruder_id(), "\" is not a uav of the scenario"));
    }
    out.intended.push_back(IntendedConflict{t->second, r->second, c.conflict_angle_deg(),
                                            c.severity(), c.cpa_m(), c.t_loss_s()});
  }
  return out;
}

std::string ScenariosToJson(const std::vector<Scenario>& scenarios) {
  v1::ScenarioSet set;
  for (const Scenario& s : scenarios) *set.add_scenarios() = ScenarioToProto(s);
  return MessageToJson(set);
}

absl::StatusOr<std::vector<Scenario>> ScenariosFromJson(std::string_view json) {
  v1::ScenarioSet set;
  absl::Status as_set = JsonToMessage(json, &set);
  if (!as_set.ok()) {
    v1::Scenario single;
    absl::Status as_single = JsonToMessage(json, &single);
    // The error of the form the file meant: a set has its "scenarios" array.
    if (!as_single.ok()) {
      return json.find("\"scenarios\"") != std::string_view::npos ? as_set : as_single;
    }
    *set.add_scenarios() = std::move(single);
  }
  std::vector<Scenario> out;
  out.reserve(set.scenarios_size());
  for (const v1::Scenario& s : set.scenarios()) {
    auto scenario = ScenarioFromProto(s);
    if (!scenario.ok()) return scenario.status();
    out.push_back(*std::move(scenario));
  }
  return out;
}

absl::Status WriteScenarioFile(const std::string& path, const std::vector<Scenario>& scenarios) {
  return WriteTextFile(path, ScenariosToJson(scenarios));
}

absl::StatusOr<std::vector<Scenario>> ReadScenarioFile(const std::string& path) {
  auto text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  auto scenarios = ScenariosFromJson(*text);
  if (!scenarios.ok()) {
    return absl::Status(scenarios.status().code(),
                        absl::StrCat(path, ": ", scenarios.status().message()));
  }
  return scenarios;
}

}  // namespace uavcr::io
