#include "simclient/traffic_mapping.h"

#include <cmath>
#include <string>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "core/angles.h"

namespace uavcr::sim {
namespace {

constexpr double kTurnStepMatchDeg = 1e-6;

double WrapLon180(double lon_deg) {
  double w = std::fmod(lon_deg + 180.0, 360.0);
  if (w < 0.0) w += 360.0;
  return w - 180.0;
}

}  // namespace

v1::GeoPoint GeoToProto(const GeoPoint& p) {
  v1::GeoPoint out;
  out.set_latitude_deg(p.lat_deg);
  out.set_longitude_deg(p.lon_deg);
  out.set_altitude_m(p.alt_m);
  return out;
}

GeoPoint GeoFromProto(const v1::GeoPoint& p) {
  return GeoPoint{p.latitude_deg(), p.longitude_deg(), p.altitude_m()};
}

void UavToProto(const UavState& uav, const LocalFrame& frame, v1::UavState* out) {
  const GeoPoint geo = frame.ToGeo(LocalPoint{uav.east_m, uav.north_m, uav.alt_m});
  out->set_id(uav.id);
  out->set_latitude_deg(geo.lat_deg);
  out->set_longitude_deg(WrapLon180(geo.lon_deg));
  out->set_altitude_m(geo.alt_m);
  out->set_track_deg(WrapDeg360(frame.TrackToTrue(geo, uav.track_deg)));
  out->set_ground_speed_mps(uav.speed_mps);
  out->set_vertical_speed_mps(uav.vertical_speed_mps);
  out->set_intended_track_deg(WrapDeg360(frame.TrackToTrue(geo, uav.intended_track_deg)));
  if (!uav.cooperative) out->set_cooperative(false);
}

UavState UavFromProto(const v1::UavState& uav, const LocalFrame& frame) {
  const GeoPoint geo{uav.latitude_deg(), uav.longitude_deg(), uav.altitude_m()};
  const LocalPoint local = frame.ToLocal(geo);
  UavState out;
  out.id = uav.id();
  out.east_m = local.east_m;
  out.north_m = local.north_m;
  out.alt_m = local.alt_m;
  out.track_deg = WrapDeg360(frame.TrackToLocal(geo, uav.track_deg()));
  out.speed_mps = uav.ground_speed_mps();
  out.vertical_speed_mps = uav.has_vertical_speed_mps() ? uav.vertical_speed_mps() : 0.0;
  out.intended_track_deg = uav.has_intended_track_deg()
                               ? WrapDeg360(frame.TrackToLocal(geo, uav.intended_track_deg()))
                               : out.track_deg;
  out.cooperative = uav.has_cooperative() ? uav.cooperative() : true;
  return out;
}

void TrafficToSnapshot(const Traffic& traffic, v1::TrafficSnapshot* out) {
  const LocalFrame frame(traffic.origin);
  out->clear_time();
  out->mutable_uavs()->Clear();
  out->mutable_uavs()->Reserve(traffic.size());
  for (const UavState& uav : traffic.uavs) UavToProto(uav, frame, out->add_uavs());
}

Traffic TrafficFromSnapshot(const v1::TrafficSnapshot& snapshot, const GeoPoint& origin) {
  const LocalFrame frame(origin);
  Traffic traffic;
  traffic.origin = origin;
  traffic.uavs.reserve(snapshot.uavs_size());
  for (const v1::UavState& uav : snapshot.uavs()) traffic.uavs.push_back(UavFromProto(uav, frame));
  return traffic;
}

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
      case v1::ADVISORY_ACTION_TRACK: {
        const GeoPoint at = frame.ToGeo(LocalPoint{uav.east_m, uav.north_m, uav.alt_m});
        d.target_track_deg = WrapDeg360(frame.TrackToLocal(at, adv.target_track_deg()));
        if (adv.scores_size() == kNumActions) {
          // The discrete action the scores pick, with the core's tie order (NONE, LEFT).
          d.action = Action::kNone;
          for (Action a : {Action::kLeft, Action::kRight}) {
            if (adv.scores(static_cast<int>(a)) > adv.scores(static_cast<int>(d.action))) {
              d.action = a;
            }
          }
        } else {
          const double turn = AngleDiffDeg(d.target_track_deg, uav.track_deg);
          d.action = turn < 0.0 ? Action::kLeft : (turn > 0.0 ? Action::kRight : Action::kNone);
        }
        break;
      }
      default:
        return absl::InvalidArgumentError(absl::StrCat("advisory[", k, "] \"", adv.uav_id(),
                                                       "\": action ", adv.action(),
                                                       " is not LEFT, NONE, RIGHT or TRACK"));
    }
    if (adv.scores_size() == kNumActions) {
      for (int a = 0; a < kNumActions; ++a) d.scores[a] = adv.scores(a);
    }
  }
  return decision;
}

}  // namespace uavcr::sim
