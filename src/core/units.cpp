#include "virial/core/units.hpp"

#include "virial/core/parameters.hpp"

namespace virial {

Units Units::from_parameters(const ParameterSet& params) {
  Units units;
  units.length_cm = params.real("UnitLength_in_cm");
  units.mass_g = params.real("UnitMass_in_g");
  units.velocity_cm_per_s = params.real("UnitVelocity_in_cm_per_s");
  double given_g = params.real("GravityConstantInternal");
  double t = units.time_s();
  units.gravity_internal = given_g != 0 ? given_g
                                        : constants::gravity_cgs * units.mass_g * t * t /
                                              (units.length_cm * units.length_cm * units.length_cm);
  return units;
}

}  // namespace virial
