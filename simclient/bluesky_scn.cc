#include "simclient/bluesky_scn.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <unordered_map>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "core/angles.h"
#include "core/geodesy.h"
#include "core/route.h"
#include "io/route_check.h"
#include "io/uav_mapping.h"
#include "simclient/atmosphere.h"

namespace uavcr::sim {
namespace {

std::optional<double> ToDouble(absl::string_view s) {
  std::string str(s);
  if (str.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(str.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

// BlueSky's txt2alt: "FL100" = 10000 ft, otherwise feet.
std::optional<double> ParseAltFt(absl::string_view s) {
  const std::string up = absl::AsciiStrToUpper(s);
  if (up.size() >= 4 && up.rfind("FL", 0) == 0) {
    auto fl = ToDouble(absl::string_view(up).substr(2));
    if (!fl) return std::nullopt;
    return 100.0 * *fl;
  }
  return ToDouble(up);
}

// BlueSky's txt2spd: "M.8" / "M80" / ".8" / "0.8" are Mach, anything else CAS in knots.
std::optional<double> ParseSpeedTasMps(absl::string_view s, double alt_m) {
  const std::string up = absl::AsciiStrToUpper(s);
  if (up.empty()) return std::nullopt;
  if (up[0] == 'M') {
    auto m = ToDouble(absl::string_view(up).substr(1));
    if (!m) return std::nullopt;
    double mach = *m >= 20.0 ? *m * 0.01 : *m;
    return MachToTas(mach, alt_m);
  }
  if (up[0] == '.' || up.rfind("0.", 0) == 0) {
    auto m = ToDouble(up);
    if (!m) return std::nullopt;
    return MachToTas(*m, alt_m);
  }
  auto kts = ToDouble(up);
  if (!kts) return std::nullopt;
  return CasToTas(*kts * kKnotMps, alt_m);
}

// BlueSky's argument split (stack/argparser.py): an argument ends at whitespace or a comma,
// and the whitespace around a comma belongs to it. So empty fields keep their position:
// "41.4,2.16,,25" is lat, lon, (no alt), spd; a trailing comma adds no argument.
std::vector<std::string> Tokens(absl::string_view text) {
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  std::vector<std::string> out;
  size_t i = 0;
  const size_t n = text.size();
  while (i < n && space(text[i])) ++i;
  while (i < n) {
    size_t j = i;
    while (j < n && !space(text[j]) && text[j] != ',') ++j;
    out.emplace_back(text.substr(i, j - i));
    while (j < n && space(text[j])) ++j;
    if (j < n && text[j] == ',') ++j;
    while (j < n && space(text[j])) ++j;
    i = j;
  }
  return out;
}

// BlueSky upper-cases every command line, so aircraft ids match whatever their case.
std::string IdKey(absl::string_view id) { return absl::AsciiStrToUpper(id); }

// What an id may not hold to survive a line (BlueSky's separators, its quotes, our comment
// mark), or "" when it is fine.
std::string IdProblem(absl::string_view id) {
  if (id.empty()) return "is empty";
  for (const char c : id) {
    if (absl::ascii_isspace(static_cast<unsigned char>(c))) {
      return "contains whitespace, which BlueSky reads as an argument separator";
    }
    if (c == ',') return "contains a comma, which BlueSky reads as an argument separator";
    if (c == '#') return "contains '#', which starts a comment in a .scn line";
    if (c == '"' || c == '\'') return "contains a quote, which BlueSky reads as quoting";
  }
  return "";
}

// A value as import reads it back after export printed it with `format`.
double Printed(const absl::FormatSpec<double>& format, double v) {
  return std::strtod(absl::StrFormat(format, v).c_str(), nullptr);
}

// The intended track (true degrees) import gives a UAV without a `# uavcr intended_track`
// line: with a route, the track of the leg from its position to route[0] (core/route.h's
// RouteTrack, in the frame); else the heading.
double DerivedIntendedTrueDeg(const LocalFrame& frame, const GeoPoint& geo, double true_hdg_deg,
                              const std::optional<GeoPoint>& first_waypoint) {
  if (!first_waypoint) return true_hdg_deg;
  const LocalPoint p = frame.ToLocal(geo);
  const LocalPoint w = frame.ToLocal(*first_waypoint);
  UavState u;
  u.east_m = p.east_m;
  u.north_m = p.north_m;
  u.intended_track_deg = WrapDeg360(frame.TrackToLocal(geo, true_hdg_deg));
  u.route.push_back(Waypoint{w.east_m, w.north_m, w.alt_m});
  return WrapDeg360(frame.TrackToTrue(geo, RouteTrack(u)));
}

struct PendingUav {
  std::string id;
  int line = 0;  // of its CRE
  GeoPoint geo;
  double true_track_deg = 0.0;
  double speed_mps = 0.0;
  double vertical_speed_mps = 0.0;
  std::optional<double> intended_true_track_deg;
  bool cooperative = true;
  std::vector<GeoPoint> route;   // ADDWPT, in order
  std::vector<int> route_lines;  // of each ADDWPT
  std::optional<GeoPoint> dest;  // DEST lat,lon: flown after the ADDWPT waypoints
  int dest_line = 0;
};

}  // namespace

std::string ScnTime(double t_s) {
  const long long centis = std::llround(std::max(0.0, t_s) * 100.0);
  const long long s = centis / 100;
  return absl::StrFormat("%02d:%02d:%02d.%02d", s / 3600, (s / 60) % 60, s % 60, centis % 100);
}

absl::StatusOr<double> ParseScnTime(std::string_view text_in) {
  const absl::string_view text(text_in.data(), text_in.size());
  std::vector<std::string> parts =
      absl::StrSplit(std::string(absl::StripAsciiWhitespace(text)), ':');
  if (parts.empty() || parts.size() > 3) {
    return absl::InvalidArgumentError(absl::StrCat("time \"", text, "\" is not HH:MM:SS.hh"));
  }
  const double scale[] = {3600.0, 60.0, 1.0};
  double t = 0.0;
  for (size_t i = 0; i < parts.size(); ++i) {
    auto v = ToDouble(parts[i]);
    if (!v || *v < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("time \"", text, "\" is not HH:MM:SS.hh"));
    }
    t += *v * scale[i];
  }
  return t;
}

absl::StatusOr<std::string> ScenarioToScn(const Scenario& scenario,
                                          const ScnExportOptions& options) {
  const std::string where = absl::StrCat("scenario \"", absl::CHexEscape(scenario.name), "\"");
  if (scenario.name.find_first_of("\r\n") != std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": the name holds a line break, which a .scn comment cannot carry"));
  }
  std::unordered_map<std::string, int> keys;
  for (int i = 0; i < scenario.traffic.size(); ++i) {
    const std::string& id = scenario.traffic.uavs[i].id;
    const std::string uav = absl::StrCat(where, " uav[", i, "] \"", absl::CHexEscape(id), "\": ");
    if (const std::string problem = IdProblem(id); !problem.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(uav, "id ", problem, ": BlueSky cannot name this aircraft"));
    }
    if (auto [it, fresh] = keys.emplace(IdKey(id), i); !fresh) {
      return absl::InvalidArgumentError(
          absl::StrCat(uav, "id differs only in case from uav[", it->second,
                       "]'s, and BlueSky upper-cases ids, so both would be one aircraft"));
    }
  }
  const LocalFrame frame(scenario.traffic.origin);
  const std::string t0 = ScnTime(0.0);
  std::string out;
  absl::StrAppend(&out, "# BlueSky scenario written by uavcr-sim (", scenario.traffic.size(),
                  " UAVs). Speeds are CAS in kt from the ground speed (ISA, no wind),\n",
                  "# altitudes in ft, headings true. `# uavcr` lines carry what BlueSky has no "
                  "command for.\n");
  absl::StrAppend(&out, "# uavcr name ", scenario.name, "\n");
  absl::StrAppend(&out, "# uavcr seed ", scenario.seed, "\n");
  const GeoPoint& o = scenario.traffic.origin;
  absl::StrAppend(
      &out, absl::StrFormat("# uavcr origin %.17g,%.17g,%.17g\n", o.lat_deg, o.lon_deg, o.alt_m));
  if (options.asas) {
    absl::StrAppend(&out, t0, ">ASAS ON\n");
    absl::StrAppend(&out, t0,
                    absl::StrFormat(">ZONER %.6f\n", options.separation.radius_m / kNauticalMileM));
    absl::StrAppend(&out, t0,
                    absl::StrFormat(">ZONEDH %.4f\n", options.separation.half_height_m / kFootM));
    absl::StrAppend(&out, t0, absl::StrFormat(">DTLOOK %.6g\n", options.separation.lookahead_s));
  }
  if (!options.reso.empty()) absl::StrAppend(&out, t0, ">RESO ", options.reso, "\n");

  std::string tail;
  for (const UavState& uav : scenario.traffic.uavs) {
    const GeoPoint geo = frame.ToGeo(LocalPoint{uav.east_m, uav.north_m, uav.alt_m});
    const double hdg = WrapDeg360(frame.TrackToTrue(geo, uav.track_deg));
    absl::StrAppend(
        &out, t0,
        absl::StrFormat(">CRE %s,%s,%.8f,%.8f,%.6f,%.4f,%.6f\n", uav.id, options.aircraft_type,
                        geo.lat_deg, WrapDeg180(geo.lon_deg), hdg, geo.alt_m / kFootM,
                        TasToCas(uav.speed_mps, geo.alt_m) / kKnotMps));
    if (uav.vertical_speed_mps != 0.0) {
      const double target_m = geo.alt_m + uav.vertical_speed_mps * options.episode_length_s;
      absl::StrAppend(&tail, t0,
                      absl::StrFormat(">ALT %s,%.4f,%.6f\n", uav.id, target_m / kFootM,
                                      std::abs(uav.vertical_speed_mps) / kFpmMps));
    }
    if (!uav.cooperative) absl::StrAppend(&tail, t0, ">RESOOFF ", uav.id, "\n");
    for (const Waypoint& w : uav.route) {
      const GeoPoint wg = frame.ToGeo(LocalPoint{w.east_m, w.north_m, w.alt_m});
      absl::StrAppend(&tail, t0,
                      absl::StrFormat(">ADDWPT %s,%.8f,%.8f,%.4f\n", uav.id, wg.lat_deg,
                                      WrapDeg180(wg.lon_deg), wg.alt_m / kFootM));
    }
    // The comment whenever import would derive another intended track from the printed
    // line (with a route, the track from the printed position to the printed route[0]).
    const double intended = WrapDeg360(frame.TrackToTrue(geo, uav.intended_track_deg));
    double derived = hdg;
    if (!uav.route.empty()) {
      const GeoPoint w0 =
          frame.ToGeo(LocalPoint{uav.route[0].east_m, uav.route[0].north_m, uav.route[0].alt_m});
      auto printed = [](const GeoPoint& g) {
        return GeoPoint{Printed("%.8f", g.lat_deg), Printed("%.8f", WrapDeg180(g.lon_deg)),
                        Printed("%.4f", g.alt_m / kFootM) * kFootM};
      };
      derived = DerivedIntendedTrueDeg(frame, printed(geo), WrapDeg360(Printed("%.6f", hdg)),
                                       printed(w0));
    }
    if (std::abs(AngleDiffDeg(intended, derived)) > 1e-9) {
      absl::StrAppend(&out, absl::StrFormat("# uavcr intended_track %s,%.17g\n", uav.id, intended));
    }
  }
  out += tail;
  for (const IntendedConflict& c : scenario.intended) {
    const int n = scenario.traffic.size();
    if (c.target < 0 || c.target >= n || c.intruder < 0 || c.intruder >= n) continue;
    absl::StrAppend(&out, absl::StrFormat("# uavcr intended %s,%s,%.17g,%.17g,%.17g,%.17g\n",
                                          scenario.traffic.uavs[c.target].id,
                                          scenario.traffic.uavs[c.intruder].id,
                                          c.conflict_angle_deg, c.severity, c.cpa_m, c.t_loss_s));
  }
  return out;
}

absl::StatusOr<ScnImport> ScenarioFromScn(std::string_view text_in, std::string_view source_in) {
  const absl::string_view text(text_in.data(), text_in.size());
  const absl::string_view source(source_in.data(), source_in.size());
  ScnImport result;
  std::vector<PendingUav> uavs;
  std::unordered_map<std::string, int> index;
  std::optional<GeoPoint> origin;
  std::map<std::string, double> intended_tracks;
  struct PendingConflict {
    std::string target, intruder;
    double angle, severity, cpa, t_loss;
    int line;
  };
  std::vector<PendingConflict> conflicts;

  int line_no = 0;
  for (absl::string_view raw : absl::StrSplit(text, '\n')) {
    ++line_no;
    const std::string where = absl::StrCat(source, ":", line_no, ": ");
    absl::string_view line = absl::StripAsciiWhitespace(raw);
    if (line.empty()) continue;
    if (line[0] == '#') {
      absl::string_view body = absl::StripAsciiWhitespace(line.substr(1));
      if (body.rfind("uavcr ", 0) != 0) continue;
      body.remove_prefix(6);
      const size_t sp = body.find(' ');
      const std::string key(body.substr(0, sp));
      const std::string value(sp == absl::string_view::npos
                                  ? absl::string_view()
                                  : absl::StripAsciiWhitespace(body.substr(sp + 1)));
      const std::vector<std::string> parts = absl::StrSplit(value, ',');
      if (key == "name") {
        result.scenario.name = value;
      } else if (key == "seed") {
        errno = 0;
        char* end = nullptr;
        result.scenario.seed = std::strtoull(value.c_str(), &end, 10);
        if (value.empty() || errno != 0 || *end != '\0') {
          return absl::InvalidArgumentError(
              absl::StrCat(where, "seed \"", value, "\" is not an unsigned integer"));
        }
      } else if (key == "origin") {
        std::optional<double> v[3];
        if (parts.size() == 3) {
          for (int i = 0; i < 3; ++i) v[i] = ToDouble(parts[i]);
        }
        if (!v[0] || !v[1] || !v[2] || std::abs(*v[0]) > 90.0) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, "origin \"", value, "\" is not lat,lon,alt"));
        }
        origin = GeoPoint{*v[0], *v[1], *v[2]};
      } else if (key == "intended_track") {
        std::optional<double> deg = parts.size() == 2 ? ToDouble(parts[1]) : std::nullopt;
        if (!deg) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, "intended_track \"", value, "\" is not id,deg"));
        }
        intended_tracks[parts[0]] = *deg;
      } else if (key == "intended") {
        std::optional<double> v[4];
        if (parts.size() == 6) {
          for (int i = 0; i < 4; ++i) v[i] = ToDouble(parts[i + 2]);
        }
        if (!v[0] || !v[1] || !v[2] || !v[3]) {
          return absl::InvalidArgumentError(absl::StrCat(
              where, "intended \"", value, "\" is not target,intruder,angle,severity,cpa,t_loss"));
        }
        conflicts.push_back({parts[0], parts[1], *v[0], *v[1], *v[2], *v[3], line_no});
      }
      continue;
    }
    // A '#' after the command starts a comment.
    if (const size_t hash = line.find('#'); hash != absl::string_view::npos) {
      line = absl::StripAsciiWhitespace(line.substr(0, hash));
    }
    const size_t gt = line.find('>');
    if (gt == absl::string_view::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "\"", line, "\" has no time stamp (HH:MM:SS.hh>COMMAND)"));
    }
    auto t = ParseScnTime(std::string(line.substr(0, gt)));
    if (!t.ok()) return absl::InvalidArgumentError(absl::StrCat(where, t.status().message()));
    const std::vector<std::string> tok = Tokens(line.substr(gt + 1));
    if (tok.empty()) continue;
    const std::string cmd = absl::AsciiStrToUpper(tok[0]);
    const bool at_start = *t < 0.005;

    if (cmd == "CRE") {
      if (!at_start) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "CRE at ", ScnTime(*t),
                         ": a scenario holds initial states, so every CRE must be at 00:00:00.00"));
      }
      if (tok.size() < 8) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, "CRE needs id,type,lat,lon,hdg,alt,spd; got ", tok.size() - 1, " arguments"));
      }
      PendingUav u;
      u.id = tok[1];
      u.line = line_no;
      if (u.id.empty()) return absl::InvalidArgumentError(absl::StrCat(where, "CRE: id is empty"));
      auto lat = ToDouble(tok[3]);
      auto lon = ToDouble(tok[4]);
      auto hdg = ToDouble(tok[5]);
      auto alt_ft = ParseAltFt(tok[6]);
      if (!lat || std::abs(*lat) > 90.0) {
        return absl::InvalidArgumentError(absl::StrCat(where, "CRE ", u.id, ": lat \"", tok[3],
                                                       "\" is not decimal degrees in [-90, 90]"));
      }
      if (!lon) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "CRE ", u.id, ": lon \"", tok[4], "\" is not decimal degrees"));
      }
      if (!hdg) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "CRE ", u.id, ": hdg \"", tok[5], "\" is not degrees"));
      }
      if (!alt_ft) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "CRE ", u.id, ": alt \"", tok[6], "\" is not feet or FLnnn"));
      }
      u.geo = GeoPoint{*lat, *lon, *alt_ft * kFootM};
      auto spd = ParseSpeedTasMps(tok[7], u.geo.alt_m);
      if (!spd || *spd < 0.0) {
        return absl::InvalidArgumentError(absl::StrCat(where, "CRE ", u.id, ": spd \"", tok[7],
                                                       "\" is not a CAS in kt or a Mach number"));
      }
      u.true_track_deg = WrapDeg360(*hdg);
      u.speed_mps = *spd;
      if (auto [it, fresh] = index.emplace(IdKey(u.id), static_cast<int>(uavs.size())); !fresh) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "CRE ", u.id, ": id already created (", uavs[it->second].id,
                         ", line ", uavs[it->second].line, ")"));
      }
      uavs.push_back(std::move(u));
    } else if (cmd == "ALT" && at_start && tok.size() >= 4) {
      auto it = index.find(IdKey(tok[1]));
      if (it == index.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, "ALT ", tok[1], ": no CRE before it"));
      }
      auto target_ft = ParseAltFt(tok[2]);
      auto vs_fpm = ToDouble(tok[3]);
      if (!target_ft || !vs_fpm) {
        return absl::InvalidArgumentError(absl::StrCat(where, "ALT ", tok[1], ": needs alt,vs"));
      }
      PendingUav& u = uavs[it->second];
      const double dz = *target_ft * kFootM - u.geo.alt_m;
      u.vertical_speed_mps = dz == 0.0 ? 0.0 : std::copysign(std::abs(*vs_fpm) * kFpmMps, dz);
    } else if ((cmd == "ADDWPT" || cmd == "DEST") && at_start && tok.size() >= 4 &&
               ToDouble(tok[2]) && ToDouble(tok[3])) {
      // A position (lat,lon[,alt]); named waypoints and airports need BlueSky's navdata and
      // fall through to `ignored`.
      auto it = index.find(IdKey(tok[1]));
      if (it == index.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, cmd, " ", tok[1], ": no CRE before it"));
      }
      PendingUav& u = uavs[it->second];
      const double lat = *ToDouble(tok[2]);
      const double lon = *ToDouble(tok[3]);
      if (std::abs(lat) > 90.0 || std::abs(lon) > 180.0) {
        return absl::InvalidArgumentError(absl::StrCat(where, cmd, " ", tok[1], ": position ",
                                                       tok[2], ",", tok[3],
                                                       " is not lat,lon in degrees"));
      }
      // An empty alt field ("lat,lon,,spd") keeps the UAV's altitude, as in BlueSky.
      double alt_m = u.geo.alt_m;
      if (cmd == "ADDWPT" && tok.size() >= 5 && !tok[4].empty()) {
        auto alt_ft = ParseAltFt(tok[4]);
        if (!alt_ft) {
          return absl::InvalidArgumentError(absl::StrCat(where, "ADDWPT ", tok[1], ": alt \"",
                                                         tok[4], "\" is not feet or FLnnn"));
        }
        alt_m = *alt_ft * kFootM;
      }
      const GeoPoint w{lat, lon, alt_m};
      if (absl::Status st = io::CheckWaypoint(io::GeoToProto(w), ""); !st.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, cmd, " ", tok[1], ": ", st.message()));
      }
      if (cmd == "ADDWPT") {
        u.route.push_back(w);
        u.route_lines.push_back(line_no);
      } else {
        u.dest = w;
        u.dest_line = line_no;
      }
    } else if (cmd == "RESOOFF" && at_start) {
      for (size_t i = 1; i < tok.size(); ++i) {
        if (tok[i].empty()) continue;
        auto it = index.find(IdKey(tok[i]));
        if (it == index.end()) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, "RESOOFF ", tok[i], ": no CRE before it"));
        }
        // BlueSky's RESOOFF toggles the aircraft's membership.
        uavs[it->second].cooperative = !uavs[it->second].cooperative;
      }
    } else {
      result.ignored.push_back(absl::StrCat("line ", line_no, ": ", line.substr(gt + 1)));
    }
  }

  if (uavs.empty()) return absl::InvalidArgumentError(absl::StrCat(source, ": no CRE command"));
  for (const auto& [id, deg] : intended_tracks) {
    auto it = index.find(IdKey(id));
    if (it == index.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(source, ": intended_track for unknown uav \"", id, "\""));
    }
    uavs[it->second].intended_true_track_deg = deg;
  }
  if (!origin) {
    // Mean of the positions (longitudes unwrapped around the first UAV's).
    double lat = 0.0, dlon = 0.0;
    for (const PendingUav& u : uavs) {
      lat += u.geo.lat_deg;
      dlon += WrapDeg180(u.geo.lon_deg - uavs[0].geo.lon_deg);
    }
    const double n = static_cast<double>(uavs.size());
    origin = GeoPoint{lat / n, WrapDeg180(uavs[0].geo.lon_deg + dlon / n), 0.0};
  }

  // The service's bounds of a route (io/route_check.h): beyond them the local projection
  // loses precision, and past 90 deg from the origin it folds a waypoint onto another place.
  const io::RouteLimits limits;
  for (const PendingUav& u : uavs) {
    const int n = static_cast<int>(u.route.size()) + (u.dest ? 1 : 0);
    if (n > limits.max_waypoints) {
      return absl::InvalidArgumentError(
          absl::StrCat(source, ":", u.line, ": CRE ", u.id, ": route has ", n,
                       " waypoints, more than the limit of ", limits.max_waypoints));
    }
    for (int k = 0; k < n; ++k) {
      const bool dest = k == static_cast<int>(u.route.size());
      const GeoPoint& w = dest ? *u.dest : u.route[k];
      const absl::Status st = io::CheckNearOrigin(
          w, *origin, absl::StrCat("route[", k, "] (", w.lat_deg, ", ", w.lon_deg, ")"), limits);
      if (!st.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(source, ":", dest ? u.dest_line : u.route_lines[k], ": ",
                         dest ? "DEST " : "ADDWPT ", u.id, ": ", st.message()));
      }
    }
  }

  Scenario& s = result.scenario;
  s.traffic.origin = *origin;
  const LocalFrame frame(*origin);
  for (const PendingUav& u : uavs) {
    const LocalPoint p = frame.ToLocal(u.geo);
    UavState st;
    st.id = u.id;
    st.east_m = p.east_m;
    st.north_m = p.north_m;
    st.alt_m = p.alt_m;
    st.track_deg = WrapDeg360(frame.TrackToLocal(u.geo, u.true_track_deg));
    st.speed_mps = u.speed_mps;
    st.vertical_speed_mps = u.vertical_speed_mps;
    st.intended_track_deg = u.intended_true_track_deg
                                ? WrapDeg360(frame.TrackToLocal(u.geo, *u.intended_true_track_deg))
                                : st.track_deg;
    st.cooperative = u.cooperative;
    for (const GeoPoint& g : u.route) {
      const LocalPoint w = frame.ToLocal(g);
      st.route.push_back(Waypoint{w.east_m, w.north_m, w.alt_m});
    }
    if (u.dest) {
      const LocalPoint w = frame.ToLocal(*u.dest);
      st.route.push_back(Waypoint{w.east_m, w.north_m, w.alt_m});
    }
    // With a route and no `# uavcr intended_track`, the intended track is the current leg's
    // (core/route.h), from the UAV's position to its first waypoint; export writes the
    // comment whenever this would differ from the UAV's own.
    if (!u.intended_true_track_deg && !st.route.empty()) st.intended_track_deg = RouteTrack(st);
    s.traffic.uavs.push_back(std::move(st));
  }
  for (const PendingConflict& c : conflicts) {
    auto t = index.find(IdKey(c.target));
    auto r = index.find(IdKey(c.intruder));
    if (t == index.end() || r == index.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(source, ":", c.line, ": intended conflict names an unknown uav"));
    }
    s.intended.push_back(
        IntendedConflict{t->second, r->second, c.angle, c.severity, c.cpa, c.t_loss});
  }
  return result;
}

}  // namespace uavcr::sim
