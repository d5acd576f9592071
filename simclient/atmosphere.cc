#include "simclient/atmosphere.h"

#include <algorithm>
#include <cmath>

namespace uavcr::sim {
namespace {

constexpr double kP0 = 101325.0;   // Pa
constexpr double kRho0 = 1.225;    // kg/m^3
constexpr double kT0 = 288.15;     // K
constexpr double kR = 287.05287;   // J/(kg K)
constexpr double kG0 = 9.80665;    // m/s^2
constexpr double kBeta = -0.0065;  // K/m, tropospheric lapse rate
constexpr double kGamma = 1.40;

}  // namespace

Atmosphere IsaAt(double alt_m) {
  const double h = std::clamp(alt_m, -500.0, 11000.0);
  Atmosphere a;
  a.temperature_k = kT0 + kBeta * h;
  a.pressure_pa = kP0 * std::pow(a.temperature_k / kT0, -kG0 / (kBeta * kR));
  a.density_kg_m3 = a.pressure_pa / (kR * a.temperature_k);
  return a;
}

// Impact pressure from the isentropic flow relation, then the speed that gives the same
// impact pressure under the other conditions (sea level for CAS, `alt_m` for TAS).
double TasToCas(double tas_mps, double alt_m) {
  const Atmosphere a = IsaAt(alt_m);
  const double v = std::abs(tas_mps);
  const double qdyn =
      a.pressure_pa * (std::pow(1.0 + a.density_kg_m3 * v * v / (7.0 * a.pressure_pa), 3.5) - 1.0);
  const double cas = std::sqrt(7.0 * kP0 / kRho0 * (std::pow(qdyn / kP0 + 1.0, 2.0 / 7.0) - 1.0));
  return tas_mps < 0.0 ? -cas : cas;
}

double CasToTas(double cas_mps, double alt_m) {
  const Atmosphere a = IsaAt(alt_m);
  const double v = std::abs(cas_mps);
  const double qdyn = kP0 * (std::pow(1.0 + kRho0 * v * v / (7.0 * kP0), 3.5) - 1.0);
  const double tas = std::sqrt(7.0 * a.pressure_pa / a.density_kg_m3 *
                               (std::pow(1.0 + qdyn / a.pressure_pa, 2.0 / 7.0) - 1.0));
  return cas_mps < 0.0 ? -tas : tas;
}

double MachToTas(double mach, double alt_m) {
  return mach * std::sqrt(kGamma * kR * IsaAt(alt_m).temperature_k);
}

}  // namespace uavcr::sim
