#include "core/features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include "core/angles.h"
#include "core/geodesy.h"
#include "core/params.h"

namespace uavcr {
namespace {

constexpr int kPaperDim = 4;
constexpr int kOwnDim = 5;
constexpr int kSlotDim = 9;
constexpr int kRelativeDim = kOwnDim + kRelativeSlots * kSlotDim;
// t_cpa / look-ahead is clipped: nearly parallel pairs in LoS have huge |t_cpa|.
constexpr double kTcpaClip = 2.0;
// Degree is scaled by this (the paper's scenarios have at most 3 neighbours).
constexpr double kDegreeScale = 4.0;

// Ordering key of a conflict slot. Quantised so that rounding noise (the same scene seen
// from another frame) does not swap two conflicts that are equal in exact arithmetic.
using SlotKey = std::tuple<long long, long long, long long, int>;

struct Slot {
  SlotKey key;
  float values[kSlotDim];
};

void PaperRow(const LocalFrame& frame, const UavState& u, float* row) {
  const GeoPoint geo = frame.ToGeo({u.east_m, u.north_m, u.alt_m});
  const double lon = WrapDeg180(geo.lon_deg);
  const double true_track = WrapDeg360(frame.TrackToTrue(geo, u.track_deg));
  row[0] = static_cast<float>(geo.lat_deg / 180.0 + 0.5);
  row[1] = static_cast<float>(lon / 360.0 + 0.5);
  row[2] = static_cast<float>(true_track / 360.0);
  row[3] = static_cast<float>(u.speed_mps / kMaxSpeedMps);
}

void RelativeRow(const ConflictGraph& graph, const Traffic& traffic, int i,
                 const SeparationParams& separation, float* row) {
  const UavState& own = traffic.uavs[i];
  const double dev_rad = AngleDiffDeg(own.track_deg, own.intended_track_deg) * kDegToRad;
  row[0] = static_cast<float>(own.speed_mps / kMaxSpeedMps);
  row[1] = static_cast<float>(std::sin(dev_rad));
  row[2] = static_cast<float>(std::cos(dev_rad));
  row[3] = static_cast<float>(graph.Degree(i) / kDegreeScale);
  row[4] = own.cooperative ? 0.0f : 1.0f;

  // Ownship frame: x forward along the track, y to the right.
  const double psi = own.track_deg * kDegToRad;
  const Eigen::Vector2d fwd(std::sin(psi), std::cos(psi));
  const Eigen::Vector2d right(std::cos(psi), -std::sin(psi));
  const double radius = separation.radius_m;
  const double lookahead = separation.lookahead_s > 0.0 ? separation.lookahead_s : 1.0;

  std::vector<Slot> slots;
  slots.reserve(graph.EdgesOf(i).size());
  for (int e : graph.EdgesOf(i)) {
    const Conflict& c = graph.edges()[e];
    const int j = c.a == i ? c.b : c.a;
    const UavState& other = traffic.uavs[j];
    const Eigen::Vector2d dp = other.position() - own.position();
    const Eigen::Vector2d dv = other.velocity() - own.velocity();
    const double px = dp.dot(fwd), py = dp.dot(right);
    const double bearing_deg = WrapDeg360(std::atan2(py, px) * kRadToDeg);
    const PairGeometry& g = c.geometry;
    Slot s;
    s.key = {std::llround(g.t_cpa_s * 1e3), std::llround(g.d_cpa_m * 1e3),
             std::llround(bearing_deg * 1e3), j};
    s.values[0] = static_cast<float>(px / radius);
    s.values[1] = static_cast<float>(py / radius);
    s.values[2] = static_cast<float>(dv.dot(fwd) / kMaxSpeedMps);
    s.values[3] = static_cast<float>(dv.dot(right) / kMaxSpeedMps);
    s.values[4] = static_cast<float>(std::clamp(g.t_cpa_s / lookahead, -kTcpaClip, kTcpaClip));
    s.values[5] = static_cast<float>(g.d_cpa_m / radius);
    s.values[6] = g.los ? 1.0f : 0.0f;
    s.values[7] = other.cooperative ? 0.0f : 1.0f;
    s.values[8] = 1.0f;
    slots.push_back(s);
  }
  const size_t used = std::min<size_t>(slots.size(), kRelativeSlots);
  std::partial_sort(slots.begin(), slots.begin() + used, slots.end(),
                    [](const Slot& x, const Slot& y) { return x.key < y.key; });
  float* out = row + kOwnDim;
  std::fill(out, out + kRelativeSlots * kSlotDim, 0.0f);
  for (size_t k = 0; k < used; ++k) {
    std::copy(slots[k].values, slots[k].values + kSlotDim, out + k * kSlotDim);
  }
}

}  // namespace

std::string_view FeatureSetName(FeatureSet set) {
  return set == FeatureSet::kPaper ? "paper" : "relative";
}

std::optional<FeatureSet> ParseFeatureSet(std::string_view name) {
  if (name == "paper") return FeatureSet::kPaper;
  if (name == "relative") return FeatureSet::kRelative;
  return std::nullopt;
}

int FeatureDim(FeatureSet set) { return set == FeatureSet::kPaper ? kPaperDim : kRelativeDim; }

FeatureMatrix ComputeFeatures(FeatureSet set, const ConflictGraph& graph, const Traffic& traffic,
                              const std::vector<int>& nodes, const SeparationParams& separation) {
  if (graph.num_nodes() != traffic.size()) {
    throw std::invalid_argument("ComputeFeatures: graph has " + std::to_string(graph.num_nodes()) +
                                " nodes for " + std::to_string(traffic.size()) + " UAVs");
  }
  FeatureMatrix features(static_cast<Eigen::Index>(nodes.size()), FeatureDim(set));
  std::optional<LocalFrame> frame;
  if (set == FeatureSet::kPaper) frame.emplace(traffic.origin);
  for (size_t r = 0; r < nodes.size(); ++r) {
    const int i = nodes[r];
    if (i < 0 || i >= traffic.size()) {
      throw std::out_of_range("ComputeFeatures: node " + std::to_string(i) + " outside [0, " +
                              std::to_string(traffic.size()) + ")");
    }
    float* row = features.row(static_cast<Eigen::Index>(r)).data();
    if (set == FeatureSet::kPaper) {
      PaperRow(*frame, traffic.uavs[i], row);
    } else {
      RelativeRow(graph, traffic, i, separation, row);
    }
  }
  return features;
}

}  // namespace uavcr
