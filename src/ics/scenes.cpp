// The IC scenes of `virial ics`. Each scene declares its options and builds the
// particle sets; writing and --help are shared.
#include "virial/ics/scenes.hpp"

#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"
#include "virial/ics/options.hpp"
#include "virial/io/initial_conditions.hpp"

namespace virial {
namespace {

struct Generated {
  std::array<ParticleSet, kParticleTypes> types;
  std::vector<double> box;
  std::string description;
};

struct Scene {
  std::string name;
  std::string summary;
  std::function<void(SceneOptions&)> declare;
  std::function<Generated(const SceneOptions&)> generate;
};

// A cubic lattice of nx x ny x nz points with spacing dx, cell-centred, from x0 along x.
void add_lattice(ParticleSet& set, int nx, int ny, int nz, double dx, double x0) {
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) set.position.push_back({x0 + (i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx});
}

// Support radius holding `neighbours` weighted neighbours at spacing dx in 3-D.
double support_radius_3d(double neighbours, double dx) { return std::cbrt(3 * neighbours / (4 * M_PI)) * dx; }

Generated make_sod(const SceneOptions& o) {
  // The shock tube of ../shared/bench/make_sod.py: a periodic box [0,2] x [0,Ly]^2,
  // dense lattice (NL per unit length) for x < 1, light lattice (NL/2) for x > 1, equal
  // masses; interfaces at x = 1 and x = 0 = 2.
  const int nl = static_cast<int>(o.integer("nl"));
  const int k = static_cast<int>(o.integer("ybits"));
  const double gamma = o.real("gamma");
  const double rho_l = o.real("rho-left"), p_l = o.real("p-left"), p_r = o.real("p-right");
  if (nl < 4 || nl % 2 != 0) throw ConfigError("virial ics sod: --nl must be even and at least 4");
  const double ly = 2.0 / std::pow(2.0, k), dx_l = 1.0 / nl, dx_r = 2 * dx_l;
  const int ny_l = static_cast<int>(std::lround(ly / dx_l)), ny_r = static_cast<int>(std::lround(ly / dx_r));
  if (std::abs(ny_r * dx_r - ly) > 1e-12 || ny_r < 1)
    throw ConfigError("virial ics sod: --nl must make the cross-section 2/2^ybits a whole number of right-state cells");
  const double rho_r = rho_l / 8;  // equal masses with twice the spacing
  Generated g;
  ParticleSet& gas = g.types[0];
  add_lattice(gas, nl, ny_l, ny_l, dx_l, 0.0);
  const std::size_t n_left = gas.position.size();
  add_lattice(gas, nl / 2, ny_r, ny_r, dx_r, 1.0);
  const std::size_t n = gas.position.size();
  const double mass = rho_l * dx_l * dx_l * dx_l;
  const double neighbours = o.real("neighbours");
  for (std::size_t i = 0; i < n; ++i) {
    bool left = i < n_left;
    gas.velocity.push_back({0, 0, 0});
    gas.mass.push_back(mass);
    gas.id.push_back(i + 1);
    gas.internal_energy.push_back((left ? p_l / rho_l : p_r / rho_r) / (gamma - 1));
    gas.smoothing_length.push_back(support_radius_3d(neighbours, left ? dx_l : dx_r));
  }
  g.box = {2.0, ly, ly};
  g.description = format("Sod tube: %zu + %zu gas particles, box 2 x %g x %g (use BoxSize 2 %g %g)", n_left,
                         n - n_left, ly, ly, ly, ly);
  return g;
}

Generated make_cloud(const SceneOptions& o) {
  // Particles of several types at random positions in a box with Gaussian velocities:
  // for free-streaming, decomposition and I/O tests.
  const long long n = o.integer("n");
  const double box = o.real("box"), sigma = o.real("sigma"), gas_fraction = o.real("gas-fraction");
  if (n < 1) throw ConfigError("virial ics cloud: --n must be at least 1");
  std::mt19937_64 rng(static_cast<std::uint64_t>(o.integer("seed")));
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Generated g;
  for (long long i = 0; i < n; ++i) {
    int type = uniform(rng) < gas_fraction ? 0 : 1 + static_cast<int>(uniform(rng) * 2);  // gas, or type 1 or 2
    ParticleSet& set = g.types[type];
    set.position.push_back({box * uniform(rng), box * uniform(rng), box * uniform(rng)});
    set.velocity.push_back({sigma * normal(rng), sigma * normal(rng), sigma * normal(rng)});
    set.mass.push_back(1.0 / n * (0.5 + uniform(rng)));
    set.id.push_back(static_cast<std::uint64_t>(i) * 3 + 7);  // not contiguous, to catch index-as-ID bugs
    if (type == 0) {
      set.internal_energy.push_back(1.0 + uniform(rng));
      set.smoothing_length.push_back(box * std::cbrt(48.0 / n));
    }
  }
  g.box = {box};
  g.description = format("cloud: %lld particles in a box of %g", n, box);
  return g;
}

std::vector<Scene> scenes() {
  return {
      {"sod", "3-D Sod shock tube in a periodic box [0,2] x [0,Ly]^2 (the bench's make_sod.py)",
       [](SceneOptions& o) {
         o.add("nl", "96", "lattice points per unit length on the dense side");
         o.add("ybits", "3", "cross-section Ly = 2/2^ybits");
         o.add("gamma", "1.6666666666666667", "adiabatic index used to turn P into u");
         o.add("rho-left", "1", "density for x < 1 (the right side is 1/8 of it)");
         o.add("p-left", "1", "pressure for x < 1");
         o.add("p-right", "0.1", "pressure for x > 1");
         o.add("neighbours", "48", "weighted neighbours the initial SmoothingLength is set for");
       },
       make_sod},
      {"cloud", "random particles of types 0, 1, 2 in a cube with Gaussian velocities (tests)",
       [](SceneOptions& o) {
         o.add("n", "10000", "number of particles");
         o.add("box", "1", "side of the cube");
         o.add("sigma", "0.3", "velocity dispersion per axis");
         o.add("gas-fraction", "0.5", "fraction of gas (type 0) particles");
         o.add("seed", "1", "random seed");
       },
       make_cloud},
  };
}

}  // namespace

int run_ics_command(const std::vector<std::string>& args) {
  auto all = scenes();
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "virial ics SCENE [options] -o FILE\n\nscenes:\n";
    for (const auto& s : all) std::cout << "  " << s.name << std::string(10 - std::min<size_t>(9, s.name.size()), ' ') << s.summary << "\n";
    std::cout << "\nvirial ics SCENE --help lists a scene's options.\n";
    return args.empty() ? 1 : 0;
  }
  for (const auto& s : all) {
    if (s.name != args[0]) continue;
    SceneOptions options(s.name, s.summary);
    options.add("output", "", "the IC file to write (exactly this name)");
    s.declare(options);
    std::vector<std::string> rest(args.begin() + 1, args.end());
    for (const auto& a : rest)
      if (a == "--help" || a == "-h") {
        std::cout << options.help();
        return 0;
      }
    options.parse(rest);
    if (options.text("output").empty()) throw ConfigError("virial ics " + s.name + ": give the output file with -o FILE");
    Generated g = s.generate(options);
    write_initial_conditions(options.text("output"), g.types, g.box);
    std::cout << g.description << "\nwrote " << options.text("output") << "\n";
    return 0;
  }
  throw ConfigError("virial ics: unknown scene '" + args[0] + "'; virial ics --help lists them");
}

}  // namespace virial
