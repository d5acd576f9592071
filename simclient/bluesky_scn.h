// BlueSky scenario files (.scn): `HH:MM:SS.hh>COMMAND args` lines, so that our scenarios can
// be flown in BlueSky (TUDelft-CNS-ATM/bluesky) and BlueSky's in uavcr.
//
// Export writes, at 00:00:00.00:
//   ASAS ON / ZONER <NM> / ZONEDH <ft> / DTLOOK <s>   (unless asas = false; the separation
//       standard the scenario is meant for; ZONEDH is BlueSky's vertical threshold, our
//       half-height)
//   RESO <method>                                     (only when `reso` is given, e.g. MVP)
//   CRE id,type,lat,lon,hdg,alt,spd                   one per UAV
//   ALT id,alt_target,vs                              for a climbing or descending UAV
//   RESOOFF id                                        for non-cooperative UAVs (they do not
//                                                     resolve; others still avoid them)
//   ADDWPT id,lat,lon,alt                             one per route waypoint, in order (alt
//                                                     in ft)
// Units at this edge are BlueSky's: lat/lon degrees (8 decimals, ~1 mm), hdg degrees true
// (6 decimals; with no wind heading = track), alt in feet (4 decimals; BlueSky also reads
// FLnnn), spd as calibrated airspeed in knots (6 decimals): BlueSky reads a plain CRE speed
// as CAS and turns it into TAS with ISA at the given altitude, so we write
// TasToCas(ground speed) and read CasToTas(spd) (no wind: TAS = ground speed). Mach speeds
// (M.xx / 0.xx) are read with ISA's speed of sound. ALT's vs is in ft/min; its target is
// where the UAV would be after `episode_length_s`.
// What BlueSky has no command for rides in `# uavcr ...` comment lines that BlueSky skips:
// name and seed, the frame origin, an intended track differing from the one import derives
// (the heading; with a route, the track to the first waypoint), and the intended conflicts.
// Import reads them back when present; without an origin line the origin is the mean of the
// UAVs' positions at altitude 0. Export refuses (naming scenario and UAV) an id that is
// empty, holds whitespace, a comma, '#' or a quote, or differs from another only in case:
// BlueSky could not name that aircraft.
//
// Import accepts only commands at time 0 (a Scenario is a set of initial states); CRE,
// ALT (its vs), RESOOFF, ADDWPT id,lat,lon[,alt] (the route, in order) and DEST id,lat,lon
// (a last waypoint after the ADDWPT ones) are applied; ADDWPT and DEST naming a waypoint or
// an airport (BlueSky's navigation data) and other commands are reported in `ignored`.
// Arguments split as BlueSky splits them (at whitespace or a comma; an empty field keeps its
// place: `ADDWPT id,lat,lon,,spd` has no altitude, so the UAV's); ids match whatever their
// case (BlueSky upper-cases lines) and keep the spelling of their CRE. Without an
// `intended_track` comment a UAV with a route gets the track from its position to its first
// waypoint (core/route.h's RouteTrack), else its heading. Waypoints are held to the
// service's bounds of a route (io/route_check.h: altitude in [-500, 20000] m, within 100 km
// of the origin, at most 1,000), refused with the line and aircraft otherwise.
#ifndef UAVCR_SIMCLIENT_BLUESKY_SCN_H_
#define UAVCR_SIMCLIENT_BLUESKY_SCN_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/cpa.h"
#include "core/params.h"
#include "core/scenario.h"

namespace uavcr::sim {

struct ScnExportOptions {
  std::string aircraft_type = "M600";  // BlueSky aircraft type of every CRE
  bool asas = true;
  std::string reso;  // "" = no RESO line
  SeparationParams separation{};
  double episode_length_s = kEpisodeLengthS;
};

absl::StatusOr<std::string> ScenarioToScn(const Scenario& scenario,
                                          const ScnExportOptions& options = {});

struct ScnImport {
  Scenario scenario;
  std::vector<std::string> ignored;  // "line 12: HDG UAV1,90", ...
};

// `source` names the text in errors (e.g. the file name).
absl::StatusOr<ScnImport> ScenarioFromScn(std::string_view text, std::string_view source = "scn");

// "HH:MM:SS.hh" of a time in seconds (>= 0), and the inverse ("HH", "HH:MM" also accepted).
std::string ScnTime(double t_s);
absl::StatusOr<double> ParseScnTime(std::string_view text);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_BLUESKY_SCN_H_
