#include "report/episode_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <set>
#include <utility>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/detection.h"

namespace uavcr::report {
namespace {

constexpr int kLegendWidthPx = 290;
constexpr int kMarginPx = 30;

std::string Fmt(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int len = std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  std::string out;
  if (len < static_cast<int>(sizeof(buf))) {
    out.assign(buf, std::max(len, 0));
  } else {
    out.resize(len + 1);
    std::vsnprintf(out.data(), out.size(), format, copy);
    out.resize(len);
  }
  va_end(copy);
  return out;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

// Ten well-separated colours (matplotlib's tab10), then golden-angle hues.
std::string UavColour(int i) {
  static const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  if (i < 10) return kPalette[i];
  return Fmt("hsl(%d,65%%,42%%)", static_cast<int>(std::fmod(i * 137.508, 360.0)));
}

// 1, 2 or 5 times a power of ten, close to `target`.
double NiceLength(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-3))));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

struct Frame {
  double min_e, max_n, scale;
  double X(double east_m) const { return kMarginPx + (east_m - min_e) * scale; }
  double Y(double north_m) const { return kMarginPx + (max_n - north_m) * scale; }
};

// A pair where it is first seen in loss of separation (again after a break).
struct LosMark {
  Eigen::Vector2d a, b;
  int ia, ib;
  double t_s;
  bool nmac;
};

// What the picture is drawn from: positions per UAV at the decision times, then the end.
struct Scene {
  Scene() = default;
  Scene(const Scene&) = delete;  // `initial` may point into the object
  Scene& operator=(const Scene&) = delete;

  std::vector<const Traffic*> frames;
  Traffic empty;
  const Traffic* initial = &empty;  // frames.front(), or `empty` without any
  int n = 0;                        // UAVs of `initial`
  double radius = 0.0;              // of the protected circles, m
  double mark = 1.0;                // marker scale: markers shrink for crowded (city) pictures
  std::vector<Eigen::Vector2d> route_end;  // of each UAV's original route
  // The original route as drawn: from the start through the waypoints, cut where the UAV
  // would be at the episode's end at its initial speed; and the waypoints before the cut.
  std::vector<std::vector<Eigen::Vector2d>> route_points;
  std::vector<std::vector<Eigen::Vector2d>> waypoints;
  std::vector<LosMark> los_marks;

  std::string Colour(int i) const {
    return initial->uavs[i].cooperative ? UavColour(i) : std::string("#8a8a8a");
  }
};

// Map placement: the bounds of everything drawn, padded, at `scale` pixels a metre.
struct Layout {
  Frame f;
  double min_e, max_e, min_n, max_n;
  double step_m;  // grid and scale bar step
  int map_w, map_h;
  int width, height;
};

std::vector<LosMark> FindLosMarks(const EpisodeResult& result, const SeparationParams& separation) {
  std::vector<LosMark> los_marks;
  std::set<std::pair<int, int>> in_los;
  auto note_los = [&](const Traffic& t, const std::vector<Conflict>& pairs, double t_s) {
    std::set<std::pair<int, int>> now;
    for (const Conflict& c : pairs) {
      if (!c.geometry.los || c.a >= t.size() || c.b >= t.size()) continue;
      now.emplace(c.a, c.b);
      if (in_los.count({c.a, c.b}) == 0) {
        los_marks.push_back(
            {t.uavs[c.a].position(), t.uavs[c.b].position(), c.a, c.b, t_s, c.geometry.nmac});
      }
    }
    in_los = std::move(now);
  };
  for (const DecisionRecord& r : result.trace) note_los(r.traffic, r.conflicts, r.time_s);
  if (!result.final_traffic.uavs.empty()) {
    const double t_end =
        result.trace.empty()
            ? 0.0
            : result.trace.back().time_s + (result.trace.size() > 1
                                                ? result.trace[1].time_s - result.trace[0].time_s
                                                : kDecisionIntervalS);
    note_los(result.final_traffic, DetectLos(result.final_traffic, separation), t_end);
  }
  return los_marks;
}

void BuildScene(const EpisodeResult& result, const EpisodeSvgOptions& options, Scene* scene) {
  for (const DecisionRecord& r : result.trace) scene->frames.push_back(&r.traffic);
  if (!result.final_traffic.uavs.empty()) scene->frames.push_back(&result.final_traffic);
  if (!scene->frames.empty()) scene->initial = scene->frames.front();
  scene->n = scene->initial->size();
  scene->radius = options.separation.radius_m;
  scene->mark = scene->n > 40 ? 0.5 : 1.0;
  // Routes of the initial states.
  scene->route_end.resize(scene->n);
  scene->route_points.resize(scene->n);
  scene->waypoints.resize(scene->n);
  for (int i = 0; i < scene->n; ++i) {
    const UavState& u = scene->initial->uavs[i];
    double left_m = u.speed_mps * options.episode_length_s;
    Eigen::Vector2d at = u.position();
    std::vector<Eigen::Vector2d>& pts = scene->route_points[i];
    pts.push_back(at);
    // The track flown past the last waypoint: the last leg's, as the simulator sequences
    // them (core/route.h SequenceWaypoints: from one waypoint to the next; the first leg's is
    // the intended track), the intended track without a route.
    double last_track_deg = u.intended_track_deg;
    for (size_t k = 0; k < u.route.size(); ++k) {
      const Waypoint& w = u.route[k];
      const Eigen::Vector2d next(w.east_m, w.north_m);
      const double leg = (next - at).norm();
      if (leg >= left_m) {
        if (leg > 0.0) at += (next - at) * (left_m / leg);
        left_m = 0.0;
        break;
      }
      if (k > 0 && leg > 0.0) last_track_deg = TrackFromVelocity(next - at);
      left_m -= leg;
      at = next;
      scene->waypoints[i].push_back(at);
      pts.push_back(at);
    }
    if (left_m > 0.0) at += VelocityFromTrack(last_track_deg, left_m);
    pts.push_back(at);
    scene->route_end[i] = at;
  }
  scene->los_marks = FindLosMarks(result, options.separation);
}

Layout PlaceMap(const Scene& scene, const EpisodeSvgOptions& options) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double min_e = kInf, max_e = -kInf, min_n = kInf, max_n = -kInf;
  auto grow = [&](const Eigen::Vector2d& p, double pad) {
    min_e = std::min(min_e, p.x() - pad);
    max_e = std::max(max_e, p.x() + pad);
    min_n = std::min(min_n, p.y() - pad);
    max_n = std::max(max_n, p.y() + pad);
  };
  for (const Traffic* t : scene.frames) {
    for (const UavState& u : t->uavs) grow(u.position(), 0.0);
  }
  for (int i = 0; i < scene.n; ++i) {
    for (const Eigen::Vector2d& p : scene.route_points[i]) grow(p, 0.0);
  }
  for (const LosMark& m : scene.los_marks) grow(m.a, scene.radius);
  if (min_e > max_e) {  // nothing drawn
    min_e = min_n = -scene.radius;
    max_e = max_n = scene.radius;
  }
  const double pad = 0.04 * std::max(max_e - min_e, max_n - min_n) + 20.0;
  min_e -= pad;
  max_e += pad;
  min_n -= pad;
  max_n += pad;
  const double span = std::max(max_e - min_e, max_n - min_n);
  Layout l;
  l.min_e = min_e;
  l.max_e = max_e;
  l.min_n = min_n;
  l.max_n = max_n;
  l.map_w = std::max(200, options.width_px);
  l.f = Frame{min_e, max_n, l.map_w / span};
  l.map_h = static_cast<int>(std::ceil((max_n - min_n) * l.f.scale));
  l.width = l.map_w + 2 * kMarginPx + kLegendWidthPx;
  l.height = std::max(l.map_h + 2 * kMarginPx, 420 + 16 * std::min(scene.n, 20));
  l.step_m = NiceLength(span / 5.0);
  return l;
}

// The document header, the background and the map's frame.
void AppendCanvas(const Layout& l, std::string* svg) {
  *svg +=
      Fmt("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" height=\"%d\" "
          "viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n",
          l.width, l.height, l.width, l.height);
  *svg +=
      Fmt("<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"white\"/>\n", l.width, l.height);
  *svg +=
      Fmt("<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#fbfbf8\" stroke=\"#999\" "
          "stroke-width=\"1\"/>\n",
          kMarginPx, kMarginPx, l.map_w, l.map_h);
}

// Light grid at the scale bar's step.
void AppendGrid(const Layout& l, std::string* svg) {
  *svg += "<g stroke=\"#e6e6e0\" stroke-width=\"1\">\n";
  for (double e = std::ceil(l.min_e / l.step_m) * l.step_m; e < l.max_e; e += l.step_m) {
    *svg += Fmt("<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\"/>\n", l.f.X(e), kMarginPx,
                l.f.X(e), kMarginPx + l.map_h);
  }
  for (double no = std::ceil(l.min_n / l.step_m) * l.step_m; no < l.max_n; no += l.step_m) {
    *svg += Fmt("<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\"/>\n", kMarginPx, l.f.Y(no),
                kMarginPx + l.map_w, l.f.Y(no));
  }
  *svg += "</g>\n";
}

// Losses of separation, the pale discs under everything (solid colours: some renderers ignore
// opacity); AppendLosOutlines draws their outlines and the pair's line above the routes.
void AppendLosDiscs(const Scene& scene, const Frame& f, std::string* svg) {
  *svg += "<g fill=\"#fde9e9\" stroke=\"none\">\n";
  for (const LosMark& m : scene.los_marks) {
    *svg += Fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\"/>\n", f.X(m.a.x()), f.Y(m.a.y()),
                scene.radius * f.scale);
  }
  *svg += "</g>\n";
}

// Original routes, dashed.
void AppendRoutes(const Scene& scene, const Frame& f, std::string* svg) {
  *svg += "<g fill=\"none\" stroke-width=\"1.5\" stroke-dasharray=\"7 5\" opacity=\"0.7\">\n";
  for (int i = 0; i < scene.n; ++i) {
    std::string points;
    for (const Eigen::Vector2d& p : scene.route_points[i]) {
      points += Fmt("%.1f,%.1f ", f.X(p.x()), f.Y(p.y()));
    }
    *svg +=
        Fmt("<polyline points=\"%s\" stroke=\"%s\"/>\n", points.c_str(), scene.Colour(i).c_str());
  }
  *svg += "</g>\n";
  // Waypoints: open squares.
  const double h = 4.0 * scene.mark;
  *svg += "<g fill=\"white\" stroke-width=\"1.5\">\n";
  for (int i = 0; i < scene.n; ++i) {
    for (const Eigen::Vector2d& p : scene.waypoints[i]) {
      *svg +=
          Fmt("<rect class=\"waypoint\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
              "height=\"%.1f\" stroke=\"%s\"/>\n",
              f.X(p.x()) - h, f.Y(p.y()) - h, 2 * h, 2 * h, scene.Colour(i).c_str());
    }
  }
  *svg += "</g>\n";
}

void AppendLosOutlines(const Scene& scene, const Frame& f, std::string* svg) {
  *svg += "<g fill=\"none\" stroke=\"#d62728\">\n";
  for (const LosMark& m : scene.los_marks) {
    *svg +=
        Fmt("<g><title>LoS %s-%s at t=%.0f s</title><circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" "
            "stroke-width=\"1.2\"/><line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
            "stroke-width=\"1.5\"/></g>\n",
            Escape(scene.initial->uavs[m.ia].id).c_str(),
            Escape(scene.initial->uavs[m.ib].id).c_str(), m.t_s, f.X(m.a.x()), f.Y(m.a.y()),
            scene.radius * f.scale, f.X(m.a.x()), f.Y(m.a.y()), f.X(m.b.x()), f.Y(m.b.y()));
  }
  *svg += "</g>\n";
}

// Flown tracks.
void AppendTracks(const Scene& scene, const Frame& f, std::string* svg) {
  *svg +=
      Fmt("<g fill=\"none\" stroke-width=\"%.1f\" stroke-linejoin=\"round\">\n", 2.2 * scene.mark);
  for (int i = 0; i < scene.n; ++i) {
    std::string points;
    for (const Traffic* t : scene.frames) {
      if (i >= t->size()) continue;
      points += Fmt("%.1f,%.1f ", f.X(t->uavs[i].east_m), f.Y(t->uavs[i].north_m));
    }
    *svg +=
        Fmt("<polyline points=\"%s\" stroke=\"%s\"/>\n", points.c_str(), scene.Colour(i).c_str());
  }
  *svg += "</g>\n";
}

struct AdvisoryCounts {
  int left = 0, right = 0, none = 0, resume = 0;
};

// Advisories where given: a triangle pointing to the side of the turn, a dot for "keep
// heading".
AdvisoryCounts AppendAdvisories(const EpisodeResult& result, const Scene& scene, const Frame& f,
                                std::string* svg) {
  AdvisoryCounts counts;
  const double mark = scene.mark;
  *svg += "<g stroke=\"#222\" stroke-width=\"0.6\">\n";
  for (const DecisionRecord& r : result.trace) {
    for (int i = 0; i < r.traffic.size() && i < static_cast<int>(r.decision.uavs.size()); ++i) {
      const UavDecision& d = r.decision.uavs[i];
      if (!d.advised) continue;
      const UavState& u = r.traffic.uavs[i];
      const double x = f.X(u.east_m), y = f.Y(u.north_m);
      const double turn = AngleDiffDeg(d.target_track_deg, u.track_deg);
      if (d.resume) {
        // A diamond: back to the route.
        ++counts.resume;
        const double q = 6.0 * mark;
        *svg +=
            Fmt("<g class=\"resume\"><title>%s t=%.0f s: resume %+.0f deg</title><polygon "
                "points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"white\" "
                "stroke=\"%s\" stroke-width=\"2\"/></g>\n",
                Escape(u.id).c_str(), r.time_s, turn, x, y - q, x + q, y, x, y + q, x - q, y,
                scene.Colour(i).c_str());
        continue;
      }
      if (std::abs(turn) < 1e-9) {
        ++counts.none;
        *svg += Fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" stroke=\"none\"/>\n", x,
                    y, 1.8 * mark, scene.Colour(i).c_str());
        continue;
      }
      const double th = u.track_deg * kDegToRad;
      // Screen vectors (y down): forward and left of the track.
      const double fx = std::sin(th), fy = -std::cos(th);
      const double lx = -std::cos(th), ly = -std::sin(th);
      const double side = turn < 0.0 ? 1.0 : -1.0;  // left turn points left
      const double tip = 9.0 * mark, half = 4.5 * mark;
      (turn < 0.0 ? counts.left : counts.right) += 1;
      *svg +=
          Fmt("<g><title>%s t=%.0f s: %s %+.0f deg</title><polygon points=\"%.1f,%.1f %.1f,%.1f "
              "%.1f,%.1f\" fill=\"%s\"/></g>\n",
              Escape(u.id).c_str(), r.time_s, turn < 0.0 ? "L" : "R", turn, x + side * lx * tip,
              y + side * ly * tip, x + fx * half, y + fy * half, x - fx * half, y - fy * half,
              scene.Colour(i).c_str());
    }
  }
  *svg += "</g>\n";
  return counts;
}

// Start markers, ids, end dots.
void AppendMarkers(const Scene& scene, const Frame& f, bool label_ids, std::string* svg) {
  const double mark = scene.mark;
  *svg += "<g font-size=\"11\">\n";
  for (int i = 0; i < scene.n; ++i) {
    const UavState& u = scene.initial->uavs[i];
    *svg +=
        Fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"white\" stroke=\"%s\" "
            "stroke-width=\"%.1f\"/>\n",
            f.X(u.east_m), f.Y(u.north_m), 5.0 * mark, scene.Colour(i).c_str(), 2.0 * mark);
    if (label_ids) {
      *svg += Fmt("<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\">%s</text>\n", f.X(u.east_m) + 7,
                  f.Y(u.north_m) - 7, scene.Colour(i).c_str(), Escape(u.id).c_str());
    }
    const Traffic& last = *scene.frames.back();  // n > 0: there is a frame
    if (i < last.size()) {
      *svg += Fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\"/>\n",
                  f.X(last.uavs[i].east_m), f.Y(last.uavs[i].north_m), 2.5 * mark,
                  scene.Colour(i).c_str());
    }
  }
  *svg += "</g>\n";
}

// NMAC: a black cross between the pair.
void AppendNmacCrosses(const Scene& scene, const Frame& f, std::string* svg) {
  for (const LosMark& m : scene.los_marks) {
    if (!m.nmac) continue;
    const double x = f.X(0.5 * (m.a.x() + m.b.x())), y = f.Y(0.5 * (m.a.y() + m.b.y()));
    *svg +=
        Fmt("<path d=\"M %.1f %.1f l 10 10 m 0 -10 l -10 10\" stroke=\"black\" "
            "stroke-width=\"2.5\"/>\n",
            x - 5, y - 5);
  }
}

// North arrow and scale bar.
void AppendNorthAndScale(const Layout& l, std::string* svg) {
  *svg +=
      Fmt("<g font-size=\"12\" fill=\"#333\"><path d=\"M %d %d l 6 16 l -6 -5 l -6 5 z\" "
          "fill=\"#333\"/><text x=\"%d\" y=\"%d\" text-anchor=\"middle\">N</text></g>\n",
          kMarginPx + 18, kMarginPx + 22, kMarginPx + 18, kMarginPx + 50);
  const double bar_px = l.step_m * l.f.scale;
  const double bx = kMarginPx + 14, by = kMarginPx + l.map_h - 16;
  *svg +=
      Fmt("<g stroke=\"#222\" stroke-width=\"2\" fill=\"none\"><path d=\"M %.1f %.1f v 6 h %.1f v "
          "-6\"/></g>\n",
          bx, by - 6, bar_px);
  *svg += Fmt("<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\">%g m</text>\n",
              bx + bar_px / 2, by - 9, l.step_m);
}

// The legend column: title and notes, the episode's figures, the symbol key and, for up to
// 20 UAVs, one line each.
void AppendLegend(const EpisodeResult& result, const EpisodeSvgOptions& options, const Scene& scene,
                  const Layout& layout, const AdvisoryCounts& advised, std::string* svg) {
  const EpisodeStats& s = result.stats;
  const int n = scene.n;
  const int lx0 = layout.map_w + 2 * kMarginPx;
  int ly = kMarginPx + 14;
  auto line = [&](const std::string& text, const char* style = "") {
    *svg += Fmt("<text x=\"%d\" y=\"%d\" font-size=\"12\" %s>%s</text>\n", lx0, ly, style,
                Escape(text).c_str());
    ly += 17;
  };
  if (!options.title.empty()) line(options.title, "font-weight=\"bold\"");
  for (const std::string& note : options.notes) line(note);
  ly += 4;
  line(s.solved() ? "solved (no loss of separation)" : "NOT solved",
       s.solved() ? "fill=\"#2ca02c\" font-weight=\"bold\""
                  : "fill=\"#d62728\" font-weight=\"bold\"");
  line(Fmt("UAVs: %d   decisions: %d", n, s.decisions));
  line(Fmt("LoS events: %d   LoS steps: %d", s.los_events, s.los_steps));
  line(Fmt("NMAC events: %d", s.nmac_events));
  line(std::isfinite(s.min_separation_m) ? Fmt("min separation: %.1f m", s.min_separation_m)
                                         : std::string("min separation: -"));
  line(Fmt("|deviation| mean %.2f deg, max %.1f deg", s.mean_abs_deviation_deg,
           s.max_abs_deviation_deg));
  {
    const std::vector<std::string> names =
        options.action_names.empty() ? ActionSet::Paper().Names() : options.action_names;
    std::string counts = "advised:";
    for (size_t a = 0; a < names.size() && a < s.action_counts.size(); ++a) {
      counts += Fmt("%s %s %d", a > 0 ? "," : "", names[a].c_str(), s.action_counts[a]);
    }
    line(counts);
  }
  line(Fmt("R = %.0f m, half-height %.0f m, look-ahead %.0f s", options.separation.radius_m,
           options.separation.half_height_m, options.separation.lookahead_s));
  ly += 8;
  // Symbol key.
  auto key = [&](const std::string& symbol, const std::string& text) {
    *svg += Fmt("<g transform=\"translate(%d,%d)\">%s</g>\n", lx0, ly - 4, symbol.c_str());
    *svg += Fmt("<text x=\"%d\" y=\"%d\" font-size=\"12\">%s</text>\n", lx0 + 34, ly,
                Escape(text).c_str());
    ly += 18;
  };
  key("<line x1=\"0\" y1=\"0\" x2=\"26\" y2=\"0\" stroke=\"#555\" stroke-width=\"2.2\"/>",
      "flown track");
  key("<line x1=\"0\" y1=\"0\" x2=\"26\" y2=\"0\" stroke=\"#555\" stroke-width=\"1.5\" "
      "stroke-dasharray=\"7 5\"/>",
      "original route (squares: waypoints)");
  key("<circle cx=\"8\" cy=\"0\" r=\"5\" fill=\"white\" stroke=\"#555\" stroke-width=\"2\"/>",
      "start (end: dot)");
  key("<polygon points=\"4,0 13,-4.5 13,4.5\" fill=\"#999\" stroke=\"#222\" "
      "stroke-width=\"0.6\"/><polygon points=\"26,0 17,-4.5 17,4.5\" fill=\"#999\" "
      "stroke=\"#222\" stroke-width=\"0.6\"/>",
      Fmt("advisory L / R (%d / %d)", advised.left, advised.right));
  key("<circle cx=\"13\" cy=\"0\" r=\"1.8\" fill=\"#555\"/>",
      Fmt("advised: keep heading (%d)", advised.none));
  key("<polygon points=\"13,-6 19,0 13,6 7,0\" fill=\"white\" stroke=\"#555\" "
      "stroke-width=\"2\"/>",
      Fmt("resume: back to the route (%d)", advised.resume));
  key("<circle cx=\"13\" cy=\"0\" r=\"7\" fill=\"#fde9e9\" stroke=\"#d62728\"/><line "
      "x1=\"13\" y1=\"0\" x2=\"24\" y2=\"-4\" stroke=\"#d62728\" stroke-width=\"1.5\"/>",
      Fmt("loss of separation, radius R (%d drawn)", static_cast<int>(scene.los_marks.size())));
  key("<path d=\"M 8 -5 l 10 10 m 0 -10 l -10 10\" stroke=\"black\" stroke-width=\"2.5\"/>",
      "NMAC");
  if (n <= 20) {
    ly += 6;
    for (int i = 0; i < n; ++i) {
      const UavState& u = scene.initial->uavs[i];
      key(Fmt("<line x1=\"0\" y1=\"0\" x2=\"26\" y2=\"0\" stroke=\"%s\" stroke-width=\"3\"/>",
              scene.Colour(i).c_str()),
          Fmt("%s  %.1f m/s%s", u.id.c_str(), u.speed_mps, u.cooperative ? "" : "  non-coop"));
    }
  }
}

}  // namespace

std::string RenderEpisodeSvg(const EpisodeResult& result, const EpisodeSvgOptions& options) {
  Scene scene;
  BuildScene(result, options, &scene);
  const Layout layout = PlaceMap(scene, options);
  const Frame& f = layout.f;
  // Painter's order: what is drawn later lies above.
  std::string svg;
  AppendCanvas(layout, &svg);
  AppendGrid(layout, &svg);
  AppendLosDiscs(scene, f, &svg);
  AppendRoutes(scene, f, &svg);
  AppendLosOutlines(scene, f, &svg);
  AppendTracks(scene, f, &svg);
  const AdvisoryCounts advised = AppendAdvisories(result, scene, f, &svg);
  AppendMarkers(scene, f, options.label_ids, &svg);
  AppendNmacCrosses(scene, f, &svg);
  AppendNorthAndScale(layout, &svg);
  AppendLegend(result, options, scene, layout, advised, &svg);
  svg += "</svg>\n";
  return svg;
}

std::vector<std::pair<std::string, std::string>> RenderEpisodeSvgs(
    const std::vector<EpisodeResult>& episodes, const std::vector<std::string>& names,
    const EpisodeSvgOptions& common, const std::string& title_suffix) {
  std::vector<std::pair<std::string, std::string>> files;
  const size_t n = std::min(episodes.size(), names.size());
  files.reserve(n);
  EpisodeSvgOptions options = common;
  for (size_t i = 0; i < n; ++i) {
    options.title = Fmt("%s - episode %zu%s", names[i].c_str(), i, title_suffix.c_str());
    files.emplace_back(Fmt("episode_%04zu.svg", i), RenderEpisodeSvg(episodes[i], options));
  }
  return files;
}

}  // namespace uavcr::report
