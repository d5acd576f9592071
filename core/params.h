// Named defaults of the method (SPEC.md). Every value the paper gives or leaves open is
// defined here once; the README's model section lists the open choices.
#ifndef UAVCR_CORE_PARAMS_H_
#define UAVCR_CORE_PARAMS_H_

namespace uavcr {

// Paper §4.6: self-separation (well-clear) radius, NMAC radius, max airspeed and yaw rate.
inline constexpr double kSelfSeparationRadiusM = 240.0;
inline constexpr double kNmacRadiusM = 4.0;
inline constexpr double kMaxSpeedMps = 15.0;
inline constexpr double kMaxYawRateDegPerS = 90.0;

// Ours: the paper is flat. A pair is vertically separated when its altitude gap is at least
// this (the protected "puck" spans +-kDefaultHalfHeightM around each UAV's altitude).
inline constexpr double kDefaultHalfHeightM = 30.0;
// Ours: NMAC also needs a vertical gap below this.
inline constexpr double kNmacHalfHeightM = 4.0;

// Paper §4.5 / authors' scenario (DTLOOK 8): look-ahead of the conflict check.
inline constexpr double kDefaultLookaheadS = 8.0;

// Paper §4.3.2: three actions, 15 deg, one decision every 2 s; episodes of 60 s.
inline constexpr double kTurnStepDeg = 15.0;
inline constexpr double kDecisionIntervalS = 2.0;
inline constexpr double kEpisodeLengthS = 60.0;
// The longest episode the front doors (eval, fly) accept: an hour of simulated flight.
inline constexpr double kMaxEpisodeLengthS = 3600.0;
// Ours: the simulator integrates in 1 s steps (2 per decision); "time steps in LoS" are these.
inline constexpr double kSimStepS = 1.0;

// Paper Algorithm 1. spd_min is not given: the authors' scenario used 5 m/s.
inline constexpr double kScenarioSpeedMinMps = 5.0;
inline constexpr double kScenarioSpeedMaxMps = kMaxSpeedMps;
inline constexpr double kScenarioTimeToLossS = 15.0;
inline constexpr double kScenarioLookaheadS = 8.0;
inline constexpr double kScenarioRefLatDeg = 41.4;
inline constexpr double kScenarioRefLonDeg = 2.15;
// Ours: the paper is flat; scenarios fly at one altitude.
inline constexpr double kScenarioAltitudeM = 100.0;

// SPEC §3: compound conflicts share a UAV and overlap by more than this share of the
// shorter of the two conflicts' durations.
inline constexpr double kCompoundOverlapFraction = 0.10;

}  // namespace uavcr

#endif  // UAVCR_CORE_PARAMS_H_
