// The registry behind `Physics`: which words name modules, their parameter schemas, and
// the modules a run makes. Adding a module means one entry in src/physics/registry.cpp.
#pragma once
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "virial/core/parameters.hpp"
#include "virial/physics/module.hpp"

namespace virial {

// Every module's keys (component = the module's word), declared whether or not it runs:
// the parser accepts and ignores the keys of modules a scene does not name.
void declare_module_parameters(ParameterSchema& schema);

// Words of `Physics` that name modules (not gravity or hydro), in the order they run,
// whether or not this build compiled them in (-DVIRIAL_PHYSICS_MODULES).
std::vector<std::string> module_names();

// Cross-key checks of the active modules' parameters (reported into params).
void check_module_parameters(ParameterSet& params, const std::set<std::string>& physics);

// The modules the Physics words name, in registry order; each registers its fields in
// the store. Requires hydro (checked by check_module_parameters).
std::vector<std::unique_ptr<Module>> make_modules(const std::set<std::string>& physics, const ParameterSet& params,
                                                  const Units& units, Hydro& hydro, ParticleStore& store);

}  // namespace virial
