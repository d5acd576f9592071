// International Standard Atmosphere (troposphere, below 11 km) and the airspeed conversions
// BlueSky applies to the speeds of its scenario commands (bluesky/tools/aero.py: vatmos,
// vtas2cas, vcas2tas, compressible flow). Used only at the .scn file edge: uavcr speeds are
// ground speeds, and with no wind the true airspeed equals the ground speed.
//
// Units: SI (m, m/s, Pa, kg/m^3, K). Pure functions.
#ifndef UAVCR_SIMCLIENT_ATMOSPHERE_H_
#define UAVCR_SIMCLIENT_ATMOSPHERE_H_

namespace uavcr::sim {

// Unit factors of BlueSky's aero.py.
inline constexpr double kKnotMps = 0.514444;  // 1 kt in m/s
inline constexpr double kFootM = 0.3048;
inline constexpr double kFpmMps = kFootM / 60.0;  // 1 ft/min in m/s
inline constexpr double kNauticalMileM = 1852.0;

struct Atmosphere {
  double pressure_pa = 0.0;
  double density_kg_m3 = 0.0;
  double temperature_k = 0.0;
};

// ISA at geometric altitude `alt_m` (clamped to [-500, 11000] m: the troposphere model).
Atmosphere IsaAt(double alt_m);
// Calibrated airspeed of a true airspeed at an altitude, and back (negative speeds keep
// their sign). At sea level CAS == TAS; at 100 m CAS is about 0.5% below TAS.
double TasToCas(double tas_mps, double alt_m);
double CasToTas(double cas_mps, double alt_m);
// True airspeed of a Mach number at an altitude.
double MachToTas(double mach, double alt_m);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_ATMOSPHERE_H_
