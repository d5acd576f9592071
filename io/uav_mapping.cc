#include "io/uav_mapping.h"


#include "core/angles.h"

namespace uavcr::io {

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
  out->set_longitude_deg(WrapDeg180(geo.lon_deg));
  out->set_altitude_m(geo.alt_m);
  out->set_track_deg(WrapDeg360(frame.TrackToTrue(geo, uav.track_deg)));
  out->set_ground_speed_mps(uav.speed_mps);
  out->set_vertical_speed_mps(uav.vertical_speed_mps);
  out->set_intended_track_deg(WrapDeg360(frame.TrackToTrue(geo, uav.intended_track_deg)));
  if (!uav.cooperative) out->set_cooperative(false);
  out->mutable_route()->Clear();
  for (const Waypoint& w : uav.route) {
    const GeoPoint g = frame.ToGeo(LocalPoint{w.east_m, w.north_m, w.alt_m});
    v1::GeoPoint* p = out->add_route();
    p->set_latitude_deg(g.lat_deg);
    p->set_longitude_deg(WrapDeg180(g.lon_deg));
    p->set_altitude_m(g.alt_m);
  }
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
  out.route.reserve(static_cast<size_t>(uav.route_size()));
  for (const v1::GeoPoint& p : uav.route()) {
    const LocalPoint w = frame.ToLocal(GeoFromProto(p));
    out.route.push_back(Waypoint{w.east_m, w.north_m, w.alt_m});
  }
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

}  // namespace uavcr::io
