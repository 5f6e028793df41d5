#include "virial/app/run_config.hpp"

#include <cmath>
#include <filesystem>

#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"
#include "virial/physics/registry.hpp"

namespace virial {

ParameterSchema full_schema() {
  ParameterSchema schema;
  declare_core_parameters(schema);
  declare_module_parameters(schema);
  return schema;
}

ParameterSet load_parameters(const std::string& path, const ParameterSchema& schema) {
  ParameterSet params = parse_parameter_file(path, schema);
  make_run_config(params);
  params.raise_if_problems();
  return params;
}

RunConfig make_run_config(ParameterSet& params) {
  RunConfig c;
  if (!params.problems().empty()) return c;  // values may be missing; report those first
  c.init_cond_file = params.text("InitCondFile");
  c.output_dir = params.text("OutputDir");
  c.snapshot_base = params.text("SnapshotFileBase");
  c.time_begin = params.real("TimeBegin");
  c.time_max = params.real("TimeMax");
  c.max_step = params.real("MaxSizeTimestep");
  c.min_step = params.real("MinSizeTimestep");
  c.restart_interval_s = params.real("CpuTimeBetRestartFile");
  c.time_limit_s = params.real("TimeLimitCPU");
  c.files_per_snapshot = static_cast<int>(params.integer("NumFilesPerSnapshot"));
  for (const auto& w : params.words("Physics")) c.physics.insert(w);

  if (!(c.time_max > c.time_begin)) params.report_at("TimeMax", "TimeMax must be larger than TimeBegin");
  c.ic_format = static_cast<IcFormat>(params.integer("ICFormat"));  // the schema allows 1 to 3
  if (params.integer("SnapFormat") != 3) params.report_at("SnapFormat", "only SnapFormat 3 (HDF5) is written");
  c.comoving = params.integer("ComovingIntegrationOn") != 0;
  if (c.comoving) {
    if (!(c.time_begin > 0))
      params.report_at("TimeBegin", "in comoving runs TimeBegin is the initial scale factor and must be > 0");
    if (!(params.real("Hubble") > 0)) params.report_at("Hubble", "comoving runs need Hubble (H0, internal units) > 0");
    // Hydro runs in comoving variables with the a-factors of three dimensions (rho = rho_c /
    // a^3); the modules' pair terms (conduction, mixing) have no a-factors yet, and would
    // run with comoving densities and velocities as if they were physical: refused.
    if (c.has("hydro") && params.integer("NumDimensions") != 3)
      params.report_at("NumDimensions", "comoving hydro needs NumDimensions 3 (the comoving density is a^3 times the "
                                        "physical one); use ComovingIntegrationOn 0 for 1-D and 2-D runs");
    // The pressure-entropy sums are written for physical variables only (not yet checked
    // against a comoving test).
    if (c.has("hydro") && params.text("SphFormulation") == "pressure-entropy")
      params.report_at("SphFormulation", "SphFormulation pressure-entropy has no comoving form in this build; use "
                                         "density-entropy, or ComovingIntegrationOn 0");
    for (const std::string& module : module_names())
      if (c.has(module))
        params.report_at("ComovingIntegrationOn", "the effect '" + module + "' has no comoving form in this build "
                                                  "(its pair terms would see comoving densities and velocities as "
                                                  "physical); remove '" + module + "' from Physics, or use "
                                                  "ComovingIntegrationOn 0");
  }
  const bool output_list = params.integer("OutputListOn") != 0;
  if (output_list) {
    if (!params.given("OutputListFilename"))
      params.report_at("OutputListOn", "OutputListOn 1 needs OutputListFilename");
    else if (!std::filesystem::exists(params.text("OutputListFilename")))
      params.report_at("OutputListFilename", "the output list '" + params.text("OutputListFilename") + "' does not exist");
  } else if (!params.given("TimeBetSnapshot")) {
    params.report("missing required key 'TimeBetSnapshot' (needed unless OutputListOn is 1)");
  } else if (!(params.real("TimeBetSnapshot") > 0)) {
    params.report_at("TimeBetSnapshot", "TimeBetSnapshot must be > 0");
  }
  double snapshot_interval = params.given("TimeBetSnapshot") ? params.real("TimeBetSnapshot") : 0;
  if (c.comoving) {
    // Factors in a; the default is a tenth of the snapshot interval in ln a.
    if (!output_list && snapshot_interval > 0 && !(snapshot_interval > 1))
      params.report_at("TimeBetSnapshot", "in comoving runs TimeBetSnapshot is a factor in a and must be > 1");
    c.statistics_interval = params.given("TimeBetStatistics") ? params.real("TimeBetStatistics")
                            : snapshot_interval > 1            ? std::pow(snapshot_interval, 0.1)
                                                               : std::pow(c.time_max / c.time_begin, 0.01);
    if (!(c.statistics_interval > 1))
      params.report_at("TimeBetStatistics", "in comoving runs TimeBetStatistics is a factor in a and must be > 1");
  } else {
    c.statistics_interval = params.given("TimeBetStatistics") ? params.real("TimeBetStatistics")
                            : snapshot_interval > 0            ? snapshot_interval / 10
                                                               : (c.time_max - c.time_begin) / 100;
    if (!(c.statistics_interval > 0)) params.report_at("TimeBetStatistics", "TimeBetStatistics must be > 0");
  }
  if (c.max_step <= 0) params.report_at("MaxSizeTimestep", "MaxSizeTimestep must be > 0");

  c.box_size = params.reals("BoxSize");
  const int dims = static_cast<int>(params.integer("NumDimensions"));
  const bool any_size = c.box_size[0] > 0;
  const bool periodic = params.given("PeriodicBoundariesOn") ? params.integer("PeriodicBoundariesOn") != 0 : any_size;
  c.box.periodic = periodic;
  c.box.dimensions = dims;
  Vec3 size{c.box_size[0], c.box_size[0], c.box_size[0]};
  if (c.box_size.size() == 3) size = {c.box_size[0], c.box_size[1], c.box_size[2]};
  else if (c.box_size.size() != 1) params.report_at("BoxSize", "BoxSize takes one length (a cube) or three (Lx Ly Lz)");
  c.box.size = size;
  if (periodic)
    for (int k = 0; k < dims; ++k)
      if (!(size[k] > 0))
        params.report_at("BoxSize", "periodic boundaries need BoxSize > 0 along every axis in use; set "
                                    "PeriodicBoundariesOn 0 for open boundaries");
  check_module_parameters(params, c.physics);
  if (periodic && c.has("gravity") && params.integer("PMGrid") == 0)
    params.report_at("PMGrid", "gravity in a periodic box needs TreePM: set PMGrid (mesh cells per side, e.g. twice "
                               "the cube root of the particle number; at least 22 with the default PMAsmth and "
                               "PMRcut), or PeriodicBoundariesOn 0 for an isolated system; virial has no "
                               "Ewald-corrected pure tree");
  for (const std::string effect : {"viscosity", "radiation", "mhd"})
    if (c.has(effect))
      params.report_at("Physics", "the effect '" + effect + "' is not available in this build yet");
  return c;
}

}  // namespace virial
