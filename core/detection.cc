#include "core/detection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/route_path.h"

namespace uavcr {
namespace {

enum class Mode { kConflict, kLos };

bool Accept(const PairGeometry& g, Mode mode) {
  return mode == Mode::kConflict ? g.conflict : g.los;
}

struct Box {
  double x0, x1, y0, y1;
  int32_t cx0, cy0;  // lowest covered cell
};

struct CellBox {
  Box box;
  int index;
};

// Reused scratch space, one per thread.
struct Workspace {
  std::vector<Kinematics> kin;
  std::vector<int> path_of;                    // by traffic index: into `paths`, or -1 (straight)
  std::vector<PredictedPath> paths;            // the UAVs whose route turns within the look-ahead
  std::vector<int> active;                     // traffic indices with finite kinematics
  std::vector<Box> box;                        // by traffic index
  std::vector<uint64_t> entries, entries_tmp;  // cell << 32 | traffic index
  std::vector<uint32_t> counts;
  std::vector<CellBox> cell_boxes;  // the boxes of one cell, contiguous
  std::vector<Conflict> found;      // unsorted narrow-phase hits
  std::vector<uint32_t> order;
};

template <typename T>
void ReleaseIfLarge(std::vector<T>& v) {
  constexpr size_t kMaxRetainedBytes = size_t{32} << 20;
  if (v.capacity() * sizeof(T) > kMaxRetainedBytes) std::vector<T>().swap(v);
}

Workspace& ThreadWorkspace() {
  thread_local Workspace ws;
  return ws;
}

// route_horizon_s > 0: the UAVs on their routes are predicted along them up to that time
// (core/route_path.h); 0: every UAV flies straight.
void LoadKinematics(const Traffic& traffic, Workspace& ws, double route_horizon_s) {
  const int n = traffic.size();
  ws.kin.resize(n);
  ws.path_of.assign(n, -1);
  ws.paths.clear();
  ws.active.clear();
  for (int i = 0; i < n; ++i) {
    ws.kin[i] = KinematicsOf(traffic.uavs[i]);
    if (!IsFinite(ws.kin[i])) continue;
    ws.active.push_back(i);
    if (route_horizon_s > 0.0 && !traffic.uavs[i].route.empty()) {
      const PredictedPath p = PredictPath(traffic.uavs[i], route_horizon_s);
      if (!p.straight()) {
        ws.path_of[i] = static_cast<int>(ws.paths.size());
        ws.paths.push_back(p);
      }
    }
  }
}

// The geometry of traffic indices i < j: along their predicted paths when either turns,
// else ComputePair with radius_m + extra[i] + extra[j] (extra null: radius_m). Paths and
// extra radii are never both in use (the shield's reach assumes straight traffic).
PairGeometry PairOf(const Workspace& ws, const SeparationParams& params,
                    const std::vector<double>* extra, int i, int j);

std::vector<Conflict> AllPairs(const Traffic& traffic, const SeparationParams& params, Mode mode) {
  Workspace& ws = ThreadWorkspace();
  LoadKinematics(traffic, ws, mode == Mode::kConflict ? params.lookahead_s : 0.0);
  std::vector<Conflict> out;
  const int n = traffic.size();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const PairGeometry g = PairOf(ws, params, nullptr, i, j);
      if (Accept(g, mode)) out.push_back({i, j, g});
    }
  }
  return out;
}

// Whether the pair (i, j) is wanted: every pair when `involved` is null, else the pairs with
// at least one flagged UAV.
bool Wanted(const std::vector<bool>* involved, int i, int j) {
  return involved == nullptr || (*involved)[i] || (*involved)[j];
}

PairGeometry PairOf(const Workspace& ws, const SeparationParams& params,
                    const std::vector<double>* extra, int i, int j) {
  // The stored paths by reference: only the straight side of a turning pair is built.
  const int pi = ws.path_of[i], pj = ws.path_of[j];
  if (pi >= 0 && pj >= 0) return ComputePairOnPaths(ws.paths[pi], ws.paths[pj], params);
  if (pi >= 0) return ComputePairOnPaths(ws.paths[pi], StraightPath(ws.kin[j]), params);
  if (pj >= 0) return ComputePairOnPaths(StraightPath(ws.kin[i]), ws.paths[pj], params);
  if (extra == nullptr) return ComputePair(ws.kin[i], ws.kin[j], params);
  SeparationParams p = params;
  p.radius_m = params.radius_m + (*extra)[i] + (*extra)[j];
  return ComputePair(ws.kin[i], ws.kin[j], p);
}

// All pairs of the active UAVs only (the grid's fallback).
void ActivePairs(const Workspace& ws, const SeparationParams& params, Mode mode,
                 const std::vector<bool>* involved, const std::vector<double>* extra,
                 std::vector<Conflict>& out) {
  const int m = static_cast<int>(ws.active.size());
  for (int p = 0; p < m; ++p) {
    const int i = ws.active[p];
    for (int q = p + 1; q < m; ++q) {
      const int j = ws.active[q];
      if (!Wanted(involved, i, j)) continue;
      const PairGeometry g = PairOf(ws, params, extra, i, j);
      if (Accept(g, mode)) out.push_back({i, j, g});
    }
  }
}

// Stable LSD radix sort of `v` by bits [32, 32 + key_bits) (the cell); the traffic index in
// the low bits stays ascending within a cell because entries are produced in index order.
void SortByCell(std::vector<uint64_t>& v, std::vector<uint64_t>& tmp, std::vector<uint32_t>& counts,
                int key_bits) {
  if (key_bits <= 0) return;
  const int passes = (key_bits + 15) / 16;
  const int digit_bits = (key_bits + passes - 1) / passes;
  const uint64_t mask = (uint64_t{1} << digit_bits) - 1;
  tmp.resize(v.size());
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = 32 + pass * digit_bits;
    counts.assign(mask + 2, 0);
    for (uint64_t e : v) ++counts[((e >> shift) & mask) + 1];
    for (size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
    for (uint64_t e : v) tmp[counts[(e >> shift) & mask]++] = e;
    v.swap(tmp);
  }
}

// 2^16 x 2^16 cells: the cell id fits the upper half of a 64-bit entry.
constexpr int kMaxCellsPerAxisLog2 = 16;
constexpr double kMaxCellsPerAxis = double{1 << kMaxCellsPerAxisLog2};

// follow_routes: the UAVs on their routes are predicted along them (never with `extra`).
std::vector<Conflict> Grid(const Traffic& traffic, const SeparationParams& params,
                           double lookahead_s, Mode mode, const std::vector<bool>* involved,
                           const std::vector<double>* extra, bool follow_routes) {
  std::vector<Conflict> out;
  if (traffic.size() < 2) return out;
  Workspace& ws = ThreadWorkspace();
  LoadKinematics(traffic, ws, follow_routes && extra == nullptr ? lookahead_s : 0.0);
  if (ws.active.size() < 2) return out;
  // Windows only count from t = 0 on; a NaN or negative look-ahead still admits LoS (t = 0).
  const double t = lookahead_s > 0.0 ? lookahead_s : 0.0;
  const double r = std::abs(params.radius_m);
  if (std::isnan(r)) return out;  // no comparison with a NaN radius succeeds

  // Raw swept boxes and the scale of the coordinates, for the rounding margin.
  ws.box.resize(traffic.size());
  double max_extra = 0.0;
  if (extra != nullptr) {
    for (int i : ws.active) max_extra = std::max(max_extra, (*extra)[i]);
  }
  double scale = r + 2.0 * max_extra;
  for (int i : ws.active) {
    const Kinematics& k = ws.kin[i];
    const double ex = k.east_m + k.v_east_mps * t;
    const double ny = k.north_m + k.v_north_mps * t;
    Box& b = ws.box[i];
    b.x0 = std::min(k.east_m, ex);
    b.x1 = std::max(k.east_m, ex);
    b.y0 = std::min(k.north_m, ny);
    b.y1 = std::max(k.north_m, ny);
    if (ws.path_of[i] >= 0) {
      // A turning path's box holds every corner it turns at before T, and where it is at T.
      const PredictedPath& p = ws.paths[ws.path_of[i]];
      b = {k.east_m, k.east_m, k.north_m, k.north_m, 0, 0};
      const auto add = [&b](const Kinematics& line, double at) {
        const double x = line.east_m + line.v_east_mps * at;
        const double y = line.north_m + line.v_north_mps * at;
        b.x0 = std::min(b.x0, x);
        b.x1 = std::max(b.x1, x);
        b.y0 = std::min(b.y0, y);
        b.y1 = std::max(b.y1, y);
      };
      for (int s = 1; s < p.size; ++s) add(p.pieces[s].line, p.pieces[s].t_start_s);
      add(p.pieces[p.size - 1].line, t);
    }
    scale = std::max({scale, std::abs(b.x0), std::abs(b.x1), std::abs(b.y0), std::abs(b.y1)});
  }
  // Two paths that come within R of each other at some t in [0, T] have boxes within R on
  // each axis: inflating each by R/2 makes them overlap (with a reach of its own per UAV,
  // each by R/2 plus its own extra). The margin covers rounding in the box corners and in
  // ComputePair's window (errors of order ulp(scale), amplified by the square root near
  // tangency to about 1e-8 scale).
  const double base_inflate = 0.5 * r + 1e-6 * scale + 1e-3;
  double gx0 = HUGE_VAL, gy0 = HUGE_VAL, gx1 = -HUGE_VAL, gy1 = -HUGE_VAL;
  double max_box = 0.0;
  for (int i : ws.active) {
    Box& b = ws.box[i];
    const double inflate = extra == nullptr ? base_inflate : base_inflate + (*extra)[i];
    max_box = std::max(max_box, std::max(b.x1 - b.x0, b.y1 - b.y0) + 2.0 * inflate);
    b.x0 -= inflate;
    b.x1 += inflate;
    b.y0 -= inflate;
    b.y1 += inflate;
    gx0 = std::min(gx0, b.x0);
    gy0 = std::min(gy0, b.y0);
    gx1 = std::max(gx1, b.x1);
    gy1 = std::max(gy1, b.y1);
  }
  // Cells as large as the largest box, so a box covers at most 2 x 2 cells (smaller cells
  // measured slower at city density: more entries for fewer box tests).
  double cell = max_box;
  const double ext_x = gx1 - gx0, ext_y = gy1 - gy0;
  if (!std::isfinite(cell) || !std::isfinite(ext_x) || !std::isfinite(ext_y)) {
    ActivePairs(ws, params, mode, involved, extra, out);
    return out;
  }
  // Bound the grid: cells grow until each axis has at most 2^16 of them.
  cell = std::max({cell, ext_x / (kMaxCellsPerAxis - 1.0), ext_y / (kMaxCellsPerAxis - 1.0)});
  const auto cells_on = [cell](double ext) {
    return static_cast<int64_t>(std::min(std::floor(ext / cell), kMaxCellsPerAxis - 1.0)) + 1;
  };
  const int64_t nx = cells_on(ext_x), ny = cells_on(ext_y);
  // Monotone in the coordinate, so overlapping boxes have overlapping cell ranges.
  const auto cell_of = [cell](double v, double lo, int64_t n) {
    const double c = std::floor((v - lo) / cell);
    return static_cast<int32_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
  };

  ws.entries.clear();
  for (int i : ws.active) {
    Box& b = ws.box[i];
    b.cx0 = cell_of(b.x0, gx0, nx);
    b.cy0 = cell_of(b.y0, gy0, ny);
    const int32_t cx1 = cell_of(b.x1, gx0, nx), cy1 = cell_of(b.y1, gy0, ny);
    for (int64_t cy = b.cy0; cy <= cy1; ++cy) {
      for (int64_t cx = b.cx0; cx <= cx1; ++cx) {
        const uint64_t id = static_cast<uint64_t>(cy * nx + cx);
        ws.entries.push_back(id << 32 | static_cast<uint32_t>(i));
      }
    }
  }
  int key_bits = 0;
  while (key_bits < 64 && (uint64_t{1} << key_bits) < static_cast<uint64_t>(nx * ny)) ++key_bits;
  SortByCell(ws.entries, ws.entries_tmp, ws.counts, key_bits);

  // Narrow phase, cell by cell, on a contiguous copy of the cell's boxes.
  ws.found.clear();
  const size_t m = ws.entries.size();
  for (size_t s = 0; s < m;) {
    const uint64_t id = ws.entries[s] >> 32;
    size_t e = s + 1;
    while (e < m && (ws.entries[e] >> 32) == id) ++e;
    const auto cx = static_cast<int32_t>(id % static_cast<uint64_t>(nx));
    const auto cy = static_cast<int32_t>(id / static_cast<uint64_t>(nx));
    ws.cell_boxes.clear();
    for (size_t p = s; p < e; ++p) {
      const int i = static_cast<int>(ws.entries[p] & 0xffffffffu);
      ws.cell_boxes.push_back({ws.box[i], i});
    }
    // Sweep along x within the cell: after sorting by x0, the boxes that can overlap box p
    // follow it directly.
    std::sort(ws.cell_boxes.begin(), ws.cell_boxes.end(),
              [](const CellBox& u, const CellBox& v) { return u.box.x0 < v.box.x0; });
    const CellBox* boxes = ws.cell_boxes.data();
    const int count = static_cast<int>(e - s);
    for (int p = 0; p < count; ++p) {
      const Box bi = boxes[p].box;
      for (int q = p + 1; q < count && boxes[q].box.x0 <= bi.x1; ++q) {
        if (!Wanted(involved, boxes[p].index, boxes[q].index)) continue;
        const Box& bj = boxes[q].box;
        if (bi.y0 > bj.y1 || bj.y0 > bi.y1) continue;
        // Test each overlapping pair only in the lowest cell both boxes cover.
        if (std::max(bi.cx0, bj.cx0) != cx || std::max(bi.cy0, bj.cy0) != cy) continue;
        const int i = std::min(boxes[p].index, boxes[q].index);
        const int j = std::max(boxes[p].index, boxes[q].index);
        const PairGeometry g = PairOf(ws, params, extra, i, j);
        if (Accept(g, mode)) ws.found.push_back({i, j, g});
      }
    }
    s = e;
  }

  // Sort by (a, b): counting sort by a, then the short runs of equal a by b.
  const int n = traffic.size();
  ws.counts.assign(n + 1, 0);
  for (const Conflict& c : ws.found) ++ws.counts[c.a + 1];
  for (int k = 0; k < n; ++k) ws.counts[k + 1] += ws.counts[k];
  ws.order.resize(ws.found.size());
  for (size_t k = 0; k < ws.found.size(); ++k) {
    ws.order[ws.counts[ws.found[k].a]++] = static_cast<uint32_t>(k);
  }
  const auto by_b = [&ws](uint32_t x, uint32_t y) { return ws.found[x].b < ws.found[y].b; };
  for (size_t lo = 0; lo < ws.order.size();) {
    size_t hi = lo + 1;
    while (hi < ws.order.size() && ws.found[ws.order[hi]].a == ws.found[ws.order[lo]].a) ++hi;
    std::sort(ws.order.begin() + lo, ws.order.begin() + hi, by_b);
    lo = hi;
  }
  out.reserve(ws.found.size());
  for (uint32_t k : ws.order) out.push_back(ws.found[k]);
  // Keep the scratch space warm for the usual sizes, but do not let one pathological
  // snapshot pin hundreds of megabytes to a thread for good.
  ReleaseIfLarge(ws.found);
  ReleaseIfLarge(ws.order);
  ReleaseIfLarge(ws.entries);
  ReleaseIfLarge(ws.entries_tmp);
  return out;
}

}  // namespace

std::vector<Conflict> DetectAllPairs(const Traffic& traffic, const SeparationParams& params) {
  return AllPairs(traffic, params, Mode::kConflict);
}

std::vector<Conflict> DetectConflicts(const Traffic& traffic, const SeparationParams& params) {
  return Grid(traffic, params, params.lookahead_s, Mode::kConflict, nullptr, nullptr, true);
}

std::vector<Conflict> DetectConflictsInvolving(const Traffic& traffic,
                                               const std::vector<bool>& involved,
                                               const SeparationParams& params) {
  if (involved.size() != traffic.uavs.size()) {
    throw std::invalid_argument("DetectConflictsInvolving: " + std::to_string(involved.size()) +
                                " flags for " + std::to_string(traffic.uavs.size()) + " UAVs");
  }
  return Grid(traffic, params, params.lookahead_s, Mode::kConflict, &involved, nullptr, true);
}

std::vector<Conflict> DetectConflictsInvolving(const Traffic& traffic,
                                               const std::vector<bool>& involved,
                                               const std::vector<double>& extra_radius_m,
                                               const SeparationParams& params) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("DetectConflictsInvolving: " + what);
  };
  if (involved.size() != traffic.uavs.size()) {
    fail(std::to_string(involved.size()) + " flags for " + std::to_string(traffic.uavs.size()) +
         " UAVs");
  }
  if (extra_radius_m.size() != traffic.uavs.size()) {
    fail(std::to_string(extra_radius_m.size()) + " extra radii for " +
         std::to_string(traffic.uavs.size()) + " UAVs");
  }
  for (size_t i = 0; i < extra_radius_m.size(); ++i) {
    if (!(extra_radius_m[i] >= 0.0) || !std::isfinite(extra_radius_m[i])) {
      fail("extra radius of UAV " + std::to_string(i) + " is " + std::to_string(extra_radius_m[i]) +
           ", not finite and >= 0");
    }
  }
  return Grid(traffic, params, params.lookahead_s, Mode::kConflict, &involved, &extra_radius_m,
              false);
}

std::vector<Conflict> DetectLos(const Traffic& traffic, const SeparationParams& params) {
  return Grid(traffic, params, 0.0, Mode::kLos, nullptr, nullptr, false);
}

std::vector<Conflict> DetectLosAllPairs(const Traffic& traffic, const SeparationParams& params) {
  return AllPairs(traffic, params, Mode::kLos);
}

}  // namespace uavcr
