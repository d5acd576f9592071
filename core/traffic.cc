#include "core/traffic.h"

#include "core/angles.h"

namespace uavcr {

Eigen::Vector2d UavState::velocity() const { return VelocityFromTrack(track_deg, speed_mps); }

}  // namespace uavcr
