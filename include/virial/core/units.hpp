// Internal units and physical constants. Internal units follow GADGET: length, mass and
// velocity from the Unit* keys (default kpc, 1e10 Msun, km/s); time = length / velocity.
#pragma once

namespace virial {

class ParameterSet;

namespace constants {  // cgs
inline constexpr double gravity_cgs = 6.6743e-8;          // cm^3 g^-1 s^-2
inline constexpr double boltzmann_cgs = 1.380649e-16;     // erg / K
inline constexpr double proton_mass_cgs = 1.67262192e-24; // g
inline constexpr double speed_of_light_cgs = 2.99792458e10;
inline constexpr double solar_mass_cgs = 1.98847e33;
inline constexpr double kiloparsec_cgs = 3.085678e21;
inline constexpr double seconds_per_gyr = 3.15576e16;
}  // namespace constants

struct Units {
  double length_cm = 3.085678e21;
  double mass_g = 1.989e43;
  double velocity_cm_per_s = 1e5;
  double gravity_internal = 0;  // G in internal units

  double time_s() const { return length_cm / velocity_cm_per_s; }
  double density_cgs() const { return mass_g / (length_cm * length_cm * length_cm); }
  double energy_per_mass_cgs() const { return velocity_cm_per_s * velocity_cm_per_s; }

  // From UnitLength_in_cm, UnitMass_in_g, UnitVelocity_in_cm_per_s and
  // GravityConstantInternal (0: G from the units).
  static Units from_parameters(const ParameterSet& params);
};

}  // namespace virial
