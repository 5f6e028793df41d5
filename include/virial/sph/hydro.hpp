// Entropy-conserving SPH with grad-h terms (Springel & Hernquist 2002; Springel 2005,
// eqs. 5-11), in 1, 2 and 3 dimensions, periodic or open, on any number of ranks.
//
// Per step, for the active gas: ghosts of remote gas are imported; the density loop
// iterates each smoothing length H (Newton-Raphson with bisection fallback) until the
// weighted neighbour number 4/3 pi H^3 rho / m (d-dimensional analogue) is within
// MaxNumNgbDeviation of DesNumNgb; ghosts are refreshed with the new H, density and
// pressure; the force loop builds the pair list (every j with r < max(H_i, H_j)) and
// evaluates the equation of motion with Monaghan's (1997) signal-velocity viscosity,
// Balsara or Cullen & Dehnen (2010) switch, and the entropy rate from viscosity alone.
// Pressure comes from the entropy function A = P / rho^gamma. SphFormulation
// pressure-entropy (Hopkins 2013) takes P = A rho_bar^gamma from the smoothed pressure sum
// instead (pair_physics.hpp), with H still set by the mass density.
//
// Comoving runs (settings.comoving; Springel 2005, section 3): densities, smoothing
// lengths and pressures are those of the comoving positions (rho_c = a^3 rho, P_c =
// A rho_c^gamma, A the entropy function of the physical pressure); velocities are
// p = a^2 dx/dt. The pressure and viscous forces go to HydroAcceleration h (p-units,
// kicked with Timeline::hydro_kick_factor), not to TotalAcceleration; sound and signal
// speeds, dA/dt, the switches and the Courant step are physical (cosmic time). The
// a-factors are sph::Expansion (src/sph/pair_physics.hpp); when not comoving they are
// the identity and the code is the physical one, bit for bit.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "virial/core/box.hpp"
#include "virial/core/communicator.hpp"
#include "virial/core/parameters.hpp"
#include "virial/core/particles.hpp"
#include "virial/core/units.hpp"
#include "virial/domain/peano_hilbert.hpp"
#include "virial/integrate/timeline.hpp"
#include "virial/sph/kernels.hpp"

namespace virial {

enum class ViscositySwitch { None, Balsara, CullenDehnen };

// SphFormulation: the density-entropy SPH of GADGET (Springel & Hernquist 2002), or the
// pressure-entropy SPH of Hopkins (2013), whose pressure is a smoothed sum of A^(1/gamma)
// and so stays continuous across a contact (src/sph/pair_physics.hpp).
enum class SphFormulation { DensityEntropy, PressureEntropy };

struct HydroSettings {
  KernelType kernel = KernelType::Cubic;
  int dimensions = 3;
  double gamma = 5.0 / 3.0;
  double neighbours = 48;           // DesNumNgb, weighted
  double neighbour_deviation = 1;   // MaxNumNgbDeviation
  double viscosity_alpha = 1;       // ArtBulkViscConst (alpha_max for Cullen-Dehnen)
  double viscosity_alpha_min = 0.02;  // Cullen-Dehnen floor
  ViscositySwitch viscosity_switch = ViscositySwitch::Balsara;
  double courant = 0.15;
  double min_energy = 0;            // MinEgySpec, internal energy per mass
  bool limiter = true;              // Saitoh & Makino: neighbours' steps within a factor 4
  bool comoving = false;            // ComovingIntegrationOn: comoving variables (see above)
  SphFormulation formulation = SphFormulation::DensityEntropy;
  bool pressure_entropy() const { return formulation == SphFormulation::PressureEntropy; }
  static HydroSettings from_parameters(const ParameterSet& params);
};

class Hydro {
 public:
  Hydro(const HydroSettings& settings, const Communicator& comm, const Box& box, ParticleStore& store);
  ~Hydro();
  const HydroSettings& settings() const { return settings_; }

  // At the start of a run: smoothing lengths (from the ICs or a guess), densities of all
  // gas, and the entropy A from the ICs' u, or the ICs' InternalEnergy taken as A when
  // ics_hold_entropy (Flag_Entropy_ICs 1; A of the physical density, as in GADGET-2), or
  // from InitGasTemp's u (internal energy per mass) when initial_temperature_energy > 0,
  // which replaces either. Collective.
  void start(ParticleStore& store, const HilbertMapping& mapping, const Timeline& timeline, Ticks now,
             double initial_temperature_energy, bool ics_hold_entropy);

  // Densities and forces for the active gas (indices into the store, all < gas_count):
  // adds the hydrodynamic acceleration to TotalAcceleration and sets the entropy rate,
  // the signal speed and the limiter's neighbour bins. Collective.
  void compute(ParticleStore& store, std::span<const std::size_t> active_gas, const HilbertMapping& mapping,
               const Timeline& timeline, Ticks now, double* density_seconds, double* force_seconds);

  // The Courant step of gas particle i at the last compute(): internal (cosmic) time, the
  // caller converts it to the timeline's step variable.
  double courant_step(const ParticleStore& store, std::size_t i) const;
  // The largest bin particle i may take: its neighbours' smallest bin + 2 (limiter).
  int max_bin(std::size_t i) const;
  // Wakes inactive gas whose neighbours (the particles of the last force loop) now take
  // much smaller steps: their steps end early, at the first sync point the limiter
  // allows (Saitoh & Makino 2009). Collective.
  void wake_neighbours(ParticleStore& store, const Timeline& timeline, Ticks now);

  // Entropy kick over [t0, t1] (timeline times) for gas particle i, alongside the
  // velocity kick of TotalAcceleration: A += dA/dt times the cosmic time, and in comoving
  // runs p += h times the hydro kick factor.
  void kick(ParticleStore& store, std::size_t i, const Timeline& timeline, double t0, double t1) const;
  // Drift of density and smoothing length of all gas with the timeline's drift factor
  // (rho *= exp(-div v factor); comoving: div_x p and int dt / a^2).
  void drift(ParticleStore& store, double drift_factor) const;
  // Comoving runs: the hydro acceleration of gas particle i as a physical acceleration
  // d(a xdot)/dt-part, a^(2 - 3 gamma) h (GADGET-2 timestep.c), for the gravitational
  // timestep criterion; zero when not comoving (the hydro force is then in
  // TotalAcceleration already).
  Vec3 physical_hydro_acceleration(const ParticleStore& store, std::size_t i, double a) const;
  // Predicted entropy, internal energy and pressure at `time`, written into the output
  // fields Entropy (via `entropy_out`), InternalEnergy and Pressure. Comoving runs write
  // GADGET's convention: A and u physical, Density and Pressure comoving
  // (Pressure = A Density^gamma = a^(3 gamma) P).
  void prepare_output(ParticleStore& store, const Timeline& timeline, double time, std::vector<double>& entropy_out) const;
  // Sum of m u at `time` over the local gas (u physical: A rho^(gamma-1) / (gamma-1)
  // with rho = rho_c / a^3 when comoving).
  double thermal_energy(const ParticleStore& store, const Timeline& timeline, double time) const;

  // A read-only view of the last force loop's pair list, for the physics modules'
  // pair loops (DESIGN.md "One step", items 6-7). The work set is the local gas
  // [0, local) followed by the ghosts [local, local + ghosts); row k belongs to the active
  // gas particle particles[k] (a store index < local) and lists its neighbours (work-set
  // indices, every j != i with r_ij < max(H_i, H_j)) in neighbours[offsets[k] ..
  // offsets[k+1]). The columns hold the work set's values at the current time, in
  // internal units. Valid until the next compute().
  struct PairListView {
    std::size_t local = 0, ghosts = 0;
    std::span<const std::size_t> particles;
    std::span<const std::uint32_t> offsets, neighbours;
    std::span<const Vec3> positions;
    std::span<const double> mass, density, support, pressure;  // m, rho, H, P
    // The density of the equation of state: u = P / ((gamma-1) eos_density) and
    // dA = (gamma-1) du / eos_density^(gamma-1). It is rho, or rho_bar in pressure-entropy runs.
    std::span<const double> eos_density;
    // Local gas [0, local): the entropy change per unit of u added, dA_i / du_i, such that
    // the total thermal energy changes by m_i du_i ((gamma-1) / rho^(gamma-1), or its
    // pressure-entropy form, pair_physics.hpp). Valid for the rows' particles.
    std::span<const double> entropy_per_energy;
    // Per pair (parallel to neighbours): r_ij and the kernel-averaged radial gradient
    // over r, (dW/dr(r, H_i) + dW/dr(r, H_j)) / (2 r) (<= 0; 0 at r = 0), the factor the
    // modules' Brookshaw-type second derivatives share.
    std::span<const double> separation, mean_gradient_over_r;
    std::size_t work_size() const { return local + ghosts; }
  };
  // Builds the columns on first use after a compute() (modules that never ask cost
  // nothing); the per-pair values come from the force loop, which stores them only after
  // keep_pair_geometry() (the registry calls it when a scene names a module).
  PairListView pair_list();
  void keep_pair_geometry() { keep_pair_geometry_ = true; }
  // Fills values[local, local + ghosts) from the owners' values[0, local) of the same
  // field (a module field living on the work set). Collective.
  void refresh_ghosts(std::span<double> values) const;
  const Kernel& kernel() const { return kernel_; }
  const Box& box() const { return box_; }

  struct Fields {
    FieldId smoothing_length, density, entropy, entropy_rate, pressure, grad_h, div_v, curl_v, signal_speed, alpha;
    FieldId hydro_acceleration = -1;  // comoving runs only
    // Pressure-entropy runs only: the EOS density rho_bar = y / A^(1/gamma) (P = A rho_bar^gamma,
    // u = P / ((gamma-1) rho_bar)) and the grad-h correction F of the pressure sum.
    FieldId eos_density = -1, weight_correction = -1;
    // The density of the equation of state: EosDensity in pressure-entropy runs, else Density.
    FieldId thermo_density() const { return eos_density >= 0 ? eos_density : density; }
  };
  // The density of the equation of state of gas particle i: Density, or in pressure-entropy
  // runs rho_bar (u = A rho^(gamma-1) / (gamma-1) with this rho).
  double eos_density(const ParticleStore& store, std::size_t i) const;
  const Fields& fields() const { return fields_; }

  struct Work;  // the per-step working set (src/sph/hydro.cpp)

 private:
  // Pressure-entropy runs: A from the ICs' u through rho_bar, iterated, or rho_bar of the
  // A given (start()).
  void start_pressure_entropy(ParticleStore& store, const HilbertMapping& mapping, const Timeline& timeline, Ticks now,
                              bool entropy_given);
  HydroSettings settings_;
  const Communicator& comm_;
  Box box_;
  Kernel kernel_;
  Fields fields_;
  std::unique_ptr<Work> work_;
  // The a-factors of the last start() or compute() (the identity when not comoving).
  double expansion_a_ = 1;
  bool keep_pair_geometry_ = false;  // store r and the mean dW/dr / r per pair (modules)
};

}  // namespace virial
