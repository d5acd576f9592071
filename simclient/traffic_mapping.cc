#include "simclient/traffic_mapping.h"

#include <array>
#include <cmath>
#include <string>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/mvp.h"
#include "core/route.h"

namespace uavcr::sim {
namespace {

constexpr double kTurnStepMatchDeg = 1e-6;

}  // namespace

absl::StatusOr<Decision> DecisionFromResponse(const v1::GetAdvisoriesResponse& response,
                                              const Traffic& traffic) {
  std::unordered_map<std::string, int> index;
  index.reserve(traffic.uavs.size());
  for (int i = 0; i < traffic.size(); ++i) index.emplace(traffic.uavs[i].id, i);

  Decision decision = HoldAll(traffic);
  std::vector<bool> seen(traffic.uavs.size(), false);
  const LocalFrame frame(traffic.origin);
  for (int k = 0; k < response.advisories_size(); ++k) {
    const v1::Advisory& adv = response.advisories(k);
    auto it = index.find(adv.uav_id());
    if (it == index.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("advisory[", k, "]: uav_id \"", adv.uav_id(), "\" is not in the snapshot"));
    }
    const int i = it->second;
    if (seen[i]) {
      return absl::InvalidArgumentError(
          absl::StrCat("advisory[", k, "]: uav_id \"", adv.uav_id(), "\" is advised twice"));
    }
    seen[i] = true;
    const UavState& uav = traffic.uavs[i];
    UavDecision& d = decision.uavs[i];
    d.advised = true;
    switch (adv.action()) {
      case v1::ADVISORY_ACTION_LEFT:
      case v1::ADVISORY_ACTION_RIGHT: {
        d.action = adv.action() == v1::ADVISORY_ACTION_LEFT ? Action::kLeft : Action::kRight;
        // The server's delta went through its own projection of the state (1e-13 deg off):
        // the exact turn step when it is the core's, else the delta as given.
        const double step = ActionDeltaDeg(d.action);
        const double delta = std::abs(adv.delta_track_deg() - step) < kTurnStepMatchDeg
                                 ? step
                                 : adv.delta_track_deg();
        d.target_track_deg = WrapDeg360(uav.track_deg + delta);
        break;
      }
      case v1::ADVISORY_ACTION_NONE:
        d.action = Action::kNone;
        d.target_track_deg = uav.track_deg;
        break;
      case v1::ADVISORY_ACTION_RESUME:
        // Toward the next waypoint as this client holds it: the server's target went through
        // WGS84 and back (1e-12 deg off), the route is the client's own.
        d.action = Action::kNone;
        d.resume = true;
        d.target_track_deg = RouteTrack(uav);
        break;
      case v1::ADVISORY_ACTION_SET_ACTION: {
        if (adv.action_index() < kNumActions || adv.action_index() >= kMaxActions) {
          return absl::InvalidArgumentError(absl::StrCat(
              "advisory[", k, "] \"", adv.uav_id(), "\": action_index=", adv.action_index(),
              " of a SET_ACTION must lie in [3, ", kMaxActions, ")"));
        }
        d.action = static_cast<Action>(adv.action_index());
        // Track changes are whole degrees or so: the server's projection leaves 1e-13 deg,
        // which would make this client fly other bits than an in-process policy.
        const double delta = adv.delta_track_deg();
        const double snapped = std::round(delta * 1e6) / 1e6;
        d.target_track_deg = WrapDeg360(
            uav.track_deg + (std::abs(delta - snapped) < kTurnStepMatchDeg ? snapped : delta));
        break;
      }
      case v1::ADVISORY_ACTION_TRACK: {
        const GeoPoint at = frame.ToGeo(LocalPoint{uav.east_m, uav.north_m, uav.alt_m});
        d.target_track_deg = WrapDeg360(frame.TrackToLocal(at, adv.target_track_deg()));
        if (adv.scores_size() >= kNumActions && adv.scores_size() <= kMaxActions) {
          // The discrete action the scores pick, as mvp picks it.
          d.action = MvpActionOfScores(adv.scores().data(), adv.scores_size());
        } else {
          const double turn = AngleDiffDeg(d.target_track_deg, uav.track_deg);
          d.action = turn < 0.0 ? Action::kLeft : (turn > 0.0 ? Action::kRight : Action::kNone);
        }
        break;
      }
      default:
        return absl::InvalidArgumentError(absl::StrCat("advisory[", k, "] \"", adv.uav_id(),
                                                       "\": action ", adv.action(),
                                                       " is not LEFT, NONE, RIGHT, SET_ACTION, "
                                                       "TRACK or RESUME"));
    }
    if (adv.has_target_speed_mps()) d.target_speed_mps = adv.target_speed_mps();
    if (adv.has_target_vertical_speed_mps()) {
      d.target_vertical_speed_mps = adv.target_vertical_speed_mps();
    }
    if (adv.scores_size() >= kNumActions && adv.scores_size() <= kMaxActions) {
      d.scores.Reset(adv.scores_size());
      for (int a = 0; a < adv.scores_size(); ++a) d.scores[a] = adv.scores(a);
    }
    d.shield_changed = adv.shield_changed();
    if (adv.has_predicted_min_separation_m()) {
      d.predicted_min_separation_m = adv.predicted_min_separation_m();
    }
  }
  decision.unresolvable_components = response.unresolvable_components();
  return decision;
}

}  // namespace uavcr::sim
