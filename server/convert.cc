#include "server/convert.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "io/uav_mapping.h"
#include "server/proto_time.h"
#include "server/validate.h"

namespace uavcr::server {
namespace {

uavcr::v1::AdvisoryAction ToProtoAction(Action action) {
  if (ActionIndex(action) >= kNumActions) return uavcr::v1::ADVISORY_ACTION_SET_ACTION;
  switch (action) {
    case Action::kLeft:
      return uavcr::v1::ADVISORY_ACTION_LEFT;
    case Action::kNone:
      return uavcr::v1::ADVISORY_ACTION_NONE;
    case Action::kRight:
      return uavcr::v1::ADVISORY_ACTION_RIGHT;
  }
  return uavcr::v1::ADVISORY_ACTION_UNSPECIFIED;
}

}  // namespace

absl::Time SnapshotTime(const uavcr::v1::TrafficSnapshot& snapshot, absl::Time now) {
  return snapshot.has_time() ? FromProtoTime(snapshot.time()) : now;
}

GeoPoint SnapshotCentroid(const uavcr::v1::TrafficSnapshot& snapshot) {
  const int n = snapshot.uavs_size();
  if (n == 0) return GeoPoint{};
  double lat_sum = 0.0, sin_sum = 0.0, cos_sum = 0.0;
  for (const auto& s : snapshot.uavs()) {
    lat_sum += s.latitude_deg();
    sin_sum += std::sin(s.longitude_deg() * kDegToRad);
    cos_sum += std::cos(s.longitude_deg() * kDegToRad);
  }
  GeoPoint c;
  c.lat_deg = lat_sum / n;
  // atan2(0, 0) = 0 for longitudes spread evenly around the globe; the extent check refuses
  // such a snapshot anyway.
  c.lon_deg = std::atan2(sin_sum, cos_sum) * kRadToDeg;
  c.alt_m = 0.0;
  return c;
}

GeoPoint ResolveFrameOrigin(const uavcr::v1::TrafficSnapshot& snapshot,
                            const uavcr::v1::RequestOptions& options) {
  if (options.has_frame_origin()) {
    const auto& o = options.frame_origin();
    return GeoPoint{o.latitude_deg(), o.longitude_deg(), o.altitude_m()};
  }
  return SnapshotCentroid(snapshot);
}

SeparationParams ResolveSeparation(const SeparationParams& defaults,
                                   const uavcr::v1::RequestOptions& options) {
  SeparationParams p = defaults;
  if (options.has_separation()) {
    const auto& s = options.separation();
    if (s.has_radius_m()) p.radius_m = s.radius_m();
    if (s.has_half_height_m()) p.half_height_m = s.half_height_m();
    if (s.has_lookahead_s()) p.lookahead_s = s.lookahead_s();
  }
  return p;
}

absl::StatusOr<Traffic> SnapshotToTraffic(const uavcr::v1::TrafficSnapshot& snapshot,
                                          const LocalFrame& frame, absl::Time snapshot_time) {
  Traffic traffic;
  traffic.origin = frame.origin();
  traffic.uavs.resize(static_cast<size_t>(snapshot.uavs_size()));
  for (int i = 0; i < snapshot.uavs_size(); ++i) {
    const auto& s = snapshot.uavs(i);
    UavState& u = traffic.uavs[static_cast<size_t>(i)];
    // The client's mapping, so a client's traffic arrives as the client's simulator holds it.
    u = io::UavFromProto(s, frame);
    if (s.has_measured_at()) {
      // Straight-line projection to the snapshot time, in the local frame.
      const double dt = absl::ToDoubleSeconds(snapshot_time - FromProtoTime(s.measured_at()));
      const Eigen::Vector2d v = VelocityFromTrack(u.track_deg, u.speed_mps);
      u.east_m += v.x() * dt;
      u.north_m += v.y() * dt;
      u.alt_m += u.vertical_speed_mps * dt;
    }
    if (!std::isfinite(u.east_m) || !std::isfinite(u.north_m) || !std::isfinite(u.alt_m) ||
        !std::isfinite(u.track_deg) || !std::isfinite(u.intended_track_deg)) {
      return absl::InvalidArgumentError(
          absl::StrCat(UavLabel(i, s.id()),
                       ": position or track cannot be expressed in the local frame (a track "
                       "is undefined at a pole)"));
    }
  }
  return traffic;
}

void ConflictsToProto(const Traffic& traffic, const ConflictGraph& graph,
                      google::protobuf::RepeatedPtrField<uavcr::v1::Conflict>* out) {
  out->Reserve(static_cast<int>(graph.edges().size()));
  for (const Conflict& c : graph.edges()) {
    uavcr::v1::Conflict* p = out->Add();
    p->set_ownship_id(traffic.uavs[static_cast<size_t>(c.a)].id);
    p->set_intruder_id(traffic.uavs[static_cast<size_t>(c.b)].id);
    p->set_t_cpa_s(c.geometry.t_cpa_s);
    p->set_d_cpa_m(c.geometry.d_cpa_m);
    p->set_t_in_s(c.geometry.t_in_s);
    p->set_t_out_s(c.geometry.t_out_s);
    p->set_distance_m(c.geometry.distance_m);
    p->set_los(c.geometry.los);
    p->set_nmac(c.geometry.nmac);
  }
}

void CompoundConflictsToProto(
    const Traffic& traffic, const std::vector<CompoundConflict>& compounds,
    google::protobuf::RepeatedPtrField<uavcr::v1::CompoundConflict>* out) {
  out->Reserve(static_cast<int>(compounds.size()));
  for (const CompoundConflict& cc : compounds) {
    uavcr::v1::CompoundConflict* p = out->Add();
    for (const int u : cc.uavs) p->add_uav_ids(traffic.uavs[static_cast<size_t>(u)].id);
    for (const int e : cc.edges) p->add_conflict_indices(e);
    p->set_t_start_s(cc.t_start_s);
    p->set_t_end_s(cc.t_end_s);
  }
}

void DecisionToProto(const uavcr::v1::TrafficSnapshot& snapshot, const Traffic& traffic,
                     const LocalFrame& frame, const ConflictGraph& graph, const Decision& decision,
                     bool continuous, bool with_conflict_indices,
                     google::protobuf::RepeatedPtrField<uavcr::v1::Advisory>* out,
                     const ActionSet& actions) {
  const bool name_actions = !actions.is_paper();
  const int n = std::min<int>(traffic.size(), static_cast<int>(decision.uavs.size()));
  for (int i = 0; i < n; ++i) {
    const UavDecision& d = decision.uavs[static_cast<size_t>(i)];
    if (!d.advised) continue;
    const auto& s = snapshot.uavs(i);
    const UavState& u = traffic.uavs[static_cast<size_t>(i)];
    const GeoPoint at{s.latitude_deg(), s.longitude_deg(), s.altitude_m()};
    uavcr::v1::Advisory* a = out->Add();
    a->set_uav_id(u.id);
    // A shield's own advisory is a discrete turn whatever the policy (core/shield.h).
    if (d.resume) {
      a->set_action(uavcr::v1::ADVISORY_ACTION_RESUME);
    } else if (continuous && !d.shield_changed) {
      a->set_action(uavcr::v1::ADVISORY_ACTION_TRACK);
    } else {
      a->set_action(ToProtoAction(d.action));
      const int index = ActionIndex(d.action);
      if (name_actions && index >= 0 && index < actions.size()) {
        a->set_action_name(std::string(actions.Name(index)));
        a->set_action_index(index);
      }
    }
    if (!d.resume && d.target_speed_mps) a->set_target_speed_mps(*d.target_speed_mps);
    if (!d.resume && d.target_vertical_speed_mps) {
      a->set_target_vertical_speed_mps(*d.target_vertical_speed_mps);
    }
    const double target_true = WrapDeg360(frame.TrackToTrue(at, d.target_track_deg));
    a->set_target_track_deg(target_true);
    // In true terms, so that target = track + delta exactly as the client sees them.
    a->set_delta_track_deg(AngleDiffDeg(target_true, s.track_deg()));
    for (const float q : d.scores) a->add_scores(q);
    if (with_conflict_indices && i < graph.num_nodes()) {
      for (const int e : graph.EdgesOf(i)) a->add_conflict_indices(e);
    }
    a->set_shield_changed(d.shield_changed);
    if (d.predicted_min_separation_m) {
      a->set_predicted_min_separation_m(*d.predicted_min_separation_m);
    }
  }
}

}  // namespace uavcr::server
