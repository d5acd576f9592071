// Routes (issue 12): the remaining waypoints of a UAV's flight plan, and the rules that say
// where a UAV on its route is heading and when it has passed a waypoint. The simulator flies
// these rules, the resumption stage (core/resume.h) and the route figures of EpisodeStats
// read them, so "on the route" means the same thing everywhere.
//
// Conventions. UavState::route holds the waypoints still to be flown, next first.
// UavState::intended_track_deg is the track of the current leg (from the last waypoint
// passed, or from where the UAV started, to route[0]); without a route the intended track
// stands in for the route, as before routes existed. Waypoint altitudes are carried (API,
// files, BlueSky) but not flown: the method changes tracks only (SPEC §4).
//
// Pure functions, no allocation, thread-safe.
#ifndef UAVCR_CORE_ROUTE_H_
#define UAVCR_CORE_ROUTE_H_

#include "core/traffic.h"

namespace uavcr {

// A waypoint counts as passed once the UAV is within this horizontal distance of it. Two
// simulator steps of flight at the paper's top speed (2 x 1 s x 15 m/s): a UAV flying at a
// waypoint is inside it at the end of some step, and the radius is three times the turn
// radius at 15 m/s and 90 deg/s (9.5 m), so the turn onto the next leg starts early enough
// to leave no overshoot worth the name.
inline constexpr double kWaypointCaptureRadiusM = 30.0;

// "On the route" (resumption, back_on_route_rate): |track - RouteTrack| within this. Ours:
// a third of one advisory (15 deg), so one turn of any discrete policy, or a continuous
// resolution of that size, marks a UAV as advised; yet above the few degrees that a track
// reported by Remote-ID wobbles in wind (GNSS track noise) and above the bearing change a
// UAV sees over one decision on a direct course to a waypoint 200 m away after a 15 deg
// excursion.
inline constexpr double kRouteTrackToleranceDeg = 5.0;

// A UAV that follows its route re-steers only when the bearing to its waypoint moves by more
// than this from its command: rounding in positions then never changes a straight flight
// (a UAV placed on its leg flies it exactly as one holding its track), and the cross-track
// error it allows is 2e-5 x the distance to the waypoint.
inline constexpr double kRouteSteerDeadBandDeg = 1e-3;

// Track toward route[0] from the UAV's position (grid degrees, [0, 360)); the intended track
// without a route, or when the UAV sits on the waypoint.
double RouteTrack(const UavState& uav);

// |AngleDiffDeg(track, RouteTrack)| <= tolerance_deg.
bool OnRoute(const UavState& uav, double tolerance_deg = kRouteTrackToleranceDeg);

// Whether route[0] counts as passed: within the capture radius, or beyond the line through
// it square to the current leg (intended track), which a UAV pushed off its leg by an
// advisory may cross without coming near the waypoint. False without a route.
bool PassedNextWaypoint(const UavState& uav, double capture_radius_m = kWaypointCaptureRadiusM);

// Drops every passed waypoint from the front of the route (PassedNextWaypoint), setting the
// intended track to each new leg's track (from the waypoint passed to the next). After the
// last waypoint the intended track stays that of the last leg. Returns how many it dropped.
int SequenceWaypoints(UavState* uav, double capture_radius_m = kWaypointCaptureRadiusM);

// Distance still to fly along the route: to route[0], then leg by leg. Without a route,
// minus the distance made along the intended track (-(position . direction)), so that the
// difference of two values is the progress made in either case.
double RemainingRouteM(const UavState& uav);

}  // namespace uavcr

#endif  // UAVCR_CORE_ROUTE_H_
