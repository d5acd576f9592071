// One episode as a picture (SVG 1.1, no library): what people look at before the tables.
// Used by `uavcr-sim fly --svg` and the trainer's `eval --svg`, both through
// RenderEpisodeSvgs (one file per episode).
//
// Drawn from the decision trace of RunEpisode(..., keep_trace = true), north up, in the
// episode's local frame:
//   - every UAV's flown track as a polyline through its positions at the decision times and
//     at the end (one colour per UAV), a start marker (circle) with its id, an end dot;
//     non-cooperative UAVs grey;
//   - its original route dashed: from its start through its route's waypoints (open
//     squares), then along the last leg's (or without a route the intended) track, cut
//     where the UAV would be at the episode's end at its initial speed;
//   - each advisory where it was given: a small triangle pointing to the side of the turn
//     (L = left, R = right; its tooltip says which and when), a small dot for an advised
//     "keep heading", an open diamond for a resume (back to the route);
//   - the protected circle (radius R around the first UAV of the pair) and a line joining the
//     two, where a pair is first seen in loss of separation at a decision time or at the end
//     (a LoS that starts and ends between two decisions, 2 s apart, is counted in the legend's
//     figures but not drawn); a black cross between the two when it was an NMAC;
//   - a legend with the episode's figures and a scale bar in metres, north up.
// Only solid colours (no opacity), so simple renderers (ImageMagick's) draw it as browsers do.
// Pure function; thread-safe.
#ifndef UAVCR_REPORT_EPISODE_SVG_H_
#define UAVCR_REPORT_EPISODE_SVG_H_

#include <string>
#include <utility>
#include <vector>

#include "core/cpa.h"
#include "core/episode.h"

namespace uavcr::report {

struct EpisodeSvgOptions {
  std::string title;               // first legend line, e.g. "eval seed 7 episode 3 (mvp)"
  std::vector<std::string> notes;  // extra legend lines
  SeparationParams separation{};   // R of the circles, LoS test at the end
  double episode_length_s = kEpisodeLengthS;  // length of the dashed original routes
  int width_px = 900;                         // of the map; the legend adds a column
  bool label_ids = true;                      // ids at the start markers (off for city traffic)
  // Names of the advised actions by index, for the legend's counts (empty: the paper's
  // LEFT, NONE, RIGHT).
  std::vector<std::string> action_names;
};

// `result` must hold the trace (keep_trace = true); with an empty trace the picture shows
// the final traffic only.
std::string RenderEpisodeSvg(const EpisodeResult& result, const EpisodeSvgOptions& options = {});

// The pictures of a run, one per episode, as (file name, document) pairs for a directory:
// episode i is "episode_%04d.svg", titled "<names[i]> - episode <i><title_suffix>" (e.g.
// suffix " (dgn)"), with the rest of `common`. As many as the shorter of `episodes` and
// `names`.
std::vector<std::pair<std::string, std::string>> RenderEpisodeSvgs(
    const std::vector<EpisodeResult>& episodes, const std::vector<std::string>& names,
    const EpisodeSvgOptions& common, const std::string& title_suffix = "");

}  // namespace uavcr::report

#endif  // UAVCR_REPORT_EPISODE_SVG_H_
