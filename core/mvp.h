// Baseline policies: `none` (unmitigated) and a geometric resolver in the spirit of BlueSky's
// Modified Voltage Potential (bluesky/traffic/asas/mvp.py), heading only.
//   mvp            : the three actions; picks the one closest to the MVP track.
//   mvp_continuous : flies the MVP track itself (any heading change).
#ifndef UAVCR_CORE_MVP_H_
#define UAVCR_CORE_MVP_H_

#include <memory>
#include <string_view>

#include "core/cpa.h"
#include "core/policy.h"

namespace uavcr {

class NonePolicy final : public Policy {
 public:
  std::string Name() const override { return "none"; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;
};

struct MvpOptions {
  bool continuous = false;
  double zone_factor = 1.05;  // protected zone enlarged as in BlueSky
  SeparationParams separation{};
};

class MvpPolicy final : public Policy {
 public:
  explicit MvpPolicy(MvpOptions options = {});
  std::string Name() const override;
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;

  // The MVP resolution track of UAV `i` (local grid), summed over its conflicts.
  double ResolutionTrackDeg(const ConflictGraph& graph, const Traffic& traffic, int i) const;

 private:
  MvpOptions options_;
};

// "none", "mvp" or "mvp_continuous"; nullptr for any other name.
std::unique_ptr<Policy> MakeBaselinePolicy(std::string_view name,
                                           const SeparationParams& separation = {});

}  // namespace uavcr

#endif  // UAVCR_CORE_MVP_H_
