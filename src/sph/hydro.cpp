#include "virial/sph/hydro.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "pair_physics.hpp"
#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"
#include "virial/core/timers.hpp"
#include "virial/domain/ghosts.hpp"
#include "virial/tree/octree.hpp"

namespace virial {

HydroSettings HydroSettings::from_parameters(const ParameterSet& params) {
  HydroSettings s;
  s.kernel = kernel_from_name(params.text("SphKernel"));
  s.dimensions = static_cast<int>(params.integer("NumDimensions"));
  s.gamma = params.real("AdiabaticIndex");
  s.neighbours = params.real_or("DesNumNgb", default_neighbour_number(s.kernel, s.dimensions));
  s.neighbour_deviation = params.real("MaxNumNgbDeviation");
  s.viscosity_alpha = params.real("ArtBulkViscConst");
  s.viscosity_alpha_min = params.real("ArtBulkViscConstMin");
  const std::string sw = params.text("ArtViscSwitch");
  s.viscosity_switch = sw == "none" ? ViscositySwitch::None
                       : sw == "balsara" ? ViscositySwitch::Balsara
                                         : ViscositySwitch::CullenDehnen;
  s.courant = params.real("CourantFac");
  s.min_energy = params.real("MinEgySpec");
  s.limiter = params.integer("TimestepLimiter") != 0;
  s.comoving = params.integer("ComovingIntegrationOn") != 0;
  s.formulation = params.text("SphFormulation") == "pressure-entropy" ? SphFormulation::PressureEntropy
                                                                       : SphFormulation::DensityEntropy;
  return s;
}

namespace {

// A gas particle as a ghost on another rank: what density and force read of it.
struct GhostRecord {
  sph::ForceState state;
  std::int32_t bin;
  std::uint32_t index;  // on its owner
};

constexpr double kReachMargin = 1.3;  // ghosts cover kernels up to this factor beyond the current H

}  // namespace

struct Hydro::Work {
  // The gas a step sees: local gas [0, local) then ghosts [local, local + ghosts).
  std::size_t local = 0;
  std::vector<sph::ForceState> state;
  std::vector<double> support;
  std::vector<Vec3> positions;
  std::vector<int> bin;
  std::vector<int> ghost_owner;            // per ghost: owner rank
  std::vector<std::vector<std::uint32_t>> ghost_destinations;  // per rank: local particles sent as ghosts
  std::vector<std::uint32_t> ghost_index;  // per ghost: index on the owner
  Octree local_tree, ghost_tree;           // over the local gas, over the ghosts
  std::vector<int> region_of;              // local gas -> ghost region
  std::vector<GhostRegion> regions;
  std::vector<int> min_neighbour_bin;      // local gas
  // The pair list of the last force loop: neighbours of active particle
  // pair_particles[k] are pair_neighbours[pair_offsets[k] .. pair_offsets[k+1]).
  std::vector<std::size_t> pair_particles;
  std::vector<std::uint32_t> pair_offsets, pair_neighbours;
  // Columns of the work set for the modules' view of the pair list (built on demand).
  bool columns_ready = false;
  std::vector<double> mass, density, support_column, pressure, eos_density, entropy_per_energy, pair_separation,
      pair_gradient;

  // Every local or ghost particle near a box (see Octree::for_each_near_box); ghost
  // indices follow the local ones.
  template <class Visit>
  void near_box(const Vec3& lo, const Vec3& hi, double radius, bool symmetric, Visit&& visit) const {
    local_tree.for_each_near_box(lo, hi, radius, symmetric ? support.data() : nullptr,
                                 [&](std::uint32_t j) { visit(j); });
    const std::uint32_t offset = static_cast<std::uint32_t>(local);
    ghost_tree.for_each_near_box(lo, hi, radius, symmetric ? support.data() + local : nullptr,
                                 [&](std::uint32_t g) { visit(g + offset); });
  }
  // Calls batch(node, members) for each group of the local tree (the largest nodes
  // holding at most kGroupSize particles) that has a flagged particle, with the flagged
  // members only: a group gathers its candidate neighbours once for all its members.
  template <class Batch>
  void for_each_active_group(const std::vector<char>& flagged, std::uint32_t group_size, Batch&& batch) const {
    std::vector<std::uint32_t> members;
    if (local_tree.nodes().empty()) return;
    std::vector<int> stack = {0};
    while (!stack.empty()) {
      const TreeNode& node = local_tree.nodes()[stack.back()];
      stack.pop_back();
      if (node.count > group_size && !node.is_leaf()) {
        for (int c = node.child_count - 1; c >= 0; --c) stack.push_back(node.first_child + c);
        continue;
      }
      members.clear();
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k)
        if (flagged[local_tree.order()[k]]) members.push_back(local_tree.order()[k]);
      if (!members.empty()) batch(node, members);
    }
  }
  // Members of a group at most: on the Sod benchmark 16 costs 1.7x, 32 to 128 the same
  // (the gathering walk is shared by more members, each member's filter gets longer);
  // with the branch-free selection, 32 costs 1.27x and 128 1.08x (Sod NL 64, user time).
  static constexpr std::uint32_t kGroupSize = 64;
};

Hydro::Hydro(const HydroSettings& settings, const Communicator& comm, const Box& box, ParticleStore& store)
    : settings_(settings), comm_(comm), box_(box), kernel_(settings.kernel, settings.dimensions),
      work_(std::make_unique<Work>()) {
  using namespace field_flags;
  const auto gas = FieldScope::Gas;
  fields_.smoothing_length = store.add_field({"SmoothingLength", FieldType::Float64, gas,
                                              state | snapshot | from_ics, "internal length",
                                              "kernel support radius H"});
  fields_.density = store.add_field({"Density", FieldType::Float64, gas, state | snapshot, "internal density", "rho"});
  fields_.entropy = store.add_field({"Entropy", FieldType::Float64, gas, state | snapshot, "internal",
                                     "entropy function A = P / rho^gamma"});
  fields_.entropy_rate = store.add_field({"EntropyRate", FieldType::Float64, gas, state, "", "dA/dt"});
  fields_.pressure = store.add_field({"Pressure", FieldType::Float64, gas, snapshot, "internal pressure", "P"});
  fields_.grad_h = store.add_field({"GradHFactor", FieldType::Float64, gas, state, "", "f_i of the grad-h terms"});
  fields_.div_v = store.add_field({"VelocityDivergence", FieldType::Float64, gas, state, "1/internal time", ""});
  fields_.curl_v = store.add_field({"VelocityCurl", FieldType::Float64, gas, state, "1/internal time", "|curl v|"});
  fields_.signal_speed = store.add_field({"MaxSignalVelocity", FieldType::Float64, gas, state, "internal velocity", ""});
  fields_.alpha = store.add_field({"ViscosityAlpha", FieldType::Float64, gas, state, "", "viscosity coefficient"});
  if (settings_.pressure_entropy()) {
    fields_.eos_density = store.add_field({"EosDensity", FieldType::Float64, gas, state, "internal density",
                                           "rho_bar = y / A^(1/gamma) of pressure-entropy SPH"});
    fields_.weight_correction = store.add_field({"PressureSumCorrection", FieldType::Float64, gas, state, "",
                                                 "grad-h correction F of the pressure sum (Hopkins 2013)"});
  }
  if (settings_.comoving)
    fields_.hydro_acceleration =
        store.add_field({"HydroAcceleration", FieldType::Vec3, gas, state, "internal velocity / internal time",
                         "comoving hydro acceleration h = -grad_x P_c / rho_c (dp/dt = a^(3-3 gamma) h)"});
}

Hydro::~Hydro() = default;

namespace {

// The a-factors at `time` (a scale factor when comoving); the identity otherwise.
sph::Expansion expansion_at(const Timeline& timeline, double time, double gamma) {
  const Cosmology* cosmology = timeline.cosmology();
  return cosmology ? sph::Expansion::at(time, cosmology->hubble(time), gamma) : sph::Expansion{};
}

double predicted_entropy(const ParticleStore& store, const Hydro::Fields& f, const Timeline& timeline, std::size_t i,
                         double time) {
  auto a = store.get<double>(f.entropy);
  auto rate = store.get<double>(f.entropy_rate);
  auto ticks = store.get<std::int64_t>(store.core().velocity_ticks);
  return a[i] + rate[i] * timeline.cosmic_interval(timeline.time(ticks[i]), time);
}

// ---------------------------------------------------------------- the working set

// The local gas at the current time: predicted velocity and pressure, and what the
// switches need. Ghosts are dropped. Sound speeds are physical; velocities, densities and
// pressures those of the timeline's variables (comoving ones when comoving, see Expansion).
void fill_local_state(const ParticleStore& store, const Hydro::Fields& f, const HydroSettings& s,
                      const Kernel& kernel, const Timeline& timeline, double now, Hydro::Work& w) {
  const sph::Expansion e = expansion_at(timeline, now, s.gamma);
  const std::size_t n = store.gas_count();
  w.local = n;
  w.state.resize(n);
  w.support.resize(n);
  w.positions.resize(n);
  w.bin.resize(n);
  auto pos = store.get<Vec3>(store.core().position);
  auto vel = store.get<Vec3>(store.core().velocity);
  auto acc = store.get<Vec3>(store.core().acceleration);
  auto vticks = store.get<std::int64_t>(store.core().velocity_ticks);
  auto mass = store.get<double>(store.core().mass);
  auto bins = store.get<std::int32_t>(store.core().time_bin);
  auto H = store.get<double>(f.smoothing_length);
  auto rho = store.get<double>(f.density);
  auto grad_h = store.get<double>(f.grad_h);
  auto div_v = store.get<double>(f.div_v);
  auto curl_v = store.get<double>(f.curl_v);
  auto alpha = store.get<double>(f.alpha);
  const Vec3* hydro_acc = s.comoving ? store.get<Vec3>(f.hydro_acceleration).data() : nullptr;
  const bool pressure_entropy = s.pressure_entropy();
  const double* eos_rho = store.get<double>(f.thermo_density()).data();
  const double* correction = pressure_entropy ? store.get<double>(f.weight_correction).data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    sph::ForceState& st = w.state[i];
    const double t_vel = timeline.time(vticks[i]);
    st.position = pos[i];
    st.velocity = vel[i] + acc[i] * timeline.kick_factor(t_vel, now);
    if (hydro_acc) st.velocity += hydro_acc[i] * timeline.hydro_kick_factor(t_vel, now, s.gamma);
    st.mass = mass[i];
    st.support = H[i];
    st.density = rho[i];
    const double entropy = predicted_entropy(store, f, timeline, i, now);
    const double thermo_rho = eos_rho[i];
    st.pressure = thermo_rho > 0 ? entropy * std::pow(thermo_rho, s.gamma) : 0;
    st.grad_h = grad_h[i];
    st.sound_speed = thermo_rho > 0 ? std::sqrt(s.gamma * st.pressure / thermo_rho) * e.sound_speed_to_physical : 0;
    // Balsara in physical units: the peculiar div and curl (GADGET-2 hydra.c leaves the
    // Hubble flow out of the switch) against c over the physical H.
    st.balsara = s.viscosity_switch == ViscositySwitch::Balsara
                     ? sph::balsara_factor(div_v[i] * e.rate_to_physical, curl_v[i] * e.rate_to_physical,
                                           st.sound_speed, H[i] * e.a)
                     : 1.0;
    st.alpha = s.viscosity_switch == ViscositySwitch::CullenDehnen ? alpha[i] : s.viscosity_alpha;
    if (pressure_entropy) {
      st.weight = std::pow(entropy, 1 / s.gamma);
      st.weight_correction = correction[i];
    }
    st.pressure_term = !(thermo_rho > 0)  ? 0
                       : pressure_entropy ? sph::pressure_entropy_term(st.pressure, st.weight, thermo_rho)
                                          : sph::pressure_term(st);
    st.inv_support = 1.0 / H[i];
    st.gradient_norm = kernel.normalisation() * kernel.power_d(st.inv_support) * st.inv_support;
    w.support[i] = H[i];
    w.positions[i] = pos[i];
    w.bin[i] = bins[i];
  }
}

// Imports the ghosts the local gas needs: regions with the given reach per particle, and
// every remote particle within reach of them or whose own support reaches them.
void import_ghosts(const Communicator& comm, const HilbertMapping& mapping, const Box& box, Hydro::Work& w,
                   std::span<const double> reach) {
  w.state.resize(w.local);
  w.support.resize(w.local);
  w.positions.resize(w.local);
  w.bin.resize(w.local);
  w.ghost_owner.clear();
  w.ghost_index.clear();
  w.ghost_destinations.assign(comm.size(), {});
  w.columns_ready = false;
  w.local_tree.set_max_support(std::span<const double>(w.support.data(), w.local));
  w.regions = covering_regions(w.local_tree, reach, w.region_of);
  if (comm.size() > 1) {
    w.ghost_destinations = ghost_destinations(comm, w.local_tree, std::span<const double>(w.support.data(), w.local),
                                              w.regions);
    std::vector<int> source;
    auto bytes = send_ghost_records(
        comm, w.ghost_destinations, sizeof(GhostRecord),
        [&](std::uint32_t i, std::byte* out) {
          GhostRecord rec{w.state[i], w.bin[i], i};
          std::memcpy(out, &rec, sizeof rec);
        },
        &source);
    const std::size_t ghosts = bytes.size() / sizeof(GhostRecord);
    for (std::size_t g = 0; g < ghosts; ++g) {
      GhostRecord rec;
      std::memcpy(&rec, bytes.data() + g * sizeof(GhostRecord), sizeof rec);
      w.state.push_back(rec.state);
      w.support.push_back(rec.state.support);
      w.positions.push_back(rec.state.position);
      w.bin.push_back(rec.bin);
      w.ghost_owner.push_back(source[g]);
      w.ghost_index.push_back(rec.index);
    }
  }
  w.ghost_tree.build(std::span<const Vec3>(w.positions.data() + w.local, w.positions.size() - w.local), mapping, box);
  w.ghost_tree.set_max_support(std::span<const double>(w.support.data() + w.local, w.support.size() - w.local));
}

// A first smoothing length where the ICs give none: from the particles per volume of
// the particle's tree leaf, taking the leaf as a cube of its largest extent (a leaf of a
// lattice may be flat or a single row, whose own volume would be 0).
void guess_smoothing_lengths(std::span<double> H, const Octree& tree, double neighbours, int dims) {
  for (const TreeNode& node : tree.nodes()) {
    if (!node.is_leaf()) continue;
    double extent = 0;
    for (int k = 0; k < dims; ++k) extent = std::max(extent, node.hi[k] - node.lo[k]);
    if (!(extent > 0)) continue;  // a single particle: left to its neighbours below
    const double spacing = extent / std::pow(static_cast<double>(node.count), 1.0 / dims);
    const double guess = spacing * std::pow(neighbours / unit_ball_volume(dims), 1.0 / dims);
    for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
      double& h = H[tree.order()[k]];
      if (!(h > 0)) h = guess;
    }
  }
  // Particles alone in their leaf: the largest guess made (bisection shrinks it).
  double fallback = 0;
  for (double h : H) fallback = std::max(fallback, h);
  for (double& h : H)
    if (!(h > 0)) h = fallback > 0 ? fallback : 1.0;
}

// ---------------------------------------------------------------- density

struct DensityResult {
  double support, density, grad_h, div_v, curl_v;
  bool converged;
  bool uncovered = false;  // H went beyond the reach the ghosts cover: import wider, start again
  // Pressure-entropy runs: rho_bar = y / A_i^(1/gamma) and the correction F (pair_physics.hpp).
  double eos_density = 0, weight_correction = 0;
};

struct Neighbour {
  std::uint32_t index;
  double r, mass;
  Vec3 dx;  // x_i - x_j
};

// The particles near a group, with positions relative to the group's centre (nearest
// image taken once per group, not once per pair) in separate coordinate arrays, so that
// each member's distance filter is a loop the compiler vectorises.
struct CandidateSet {
  std::vector<double> x, y, z, r2, mass, support2;  // support2: H_j^2
  std::vector<std::uint32_t> index;
  void clear() {
    x.clear();
    y.clear();
    z.clear();
    mass.clear();
    support2.clear();
    index.clear();
  }
  void add(const Vec3& offset, std::uint32_t j, double m, double support) {
    x.push_back(offset.x);
    y.push_back(offset.y);
    z.push_back(offset.z);
    mass.push_back(m);
    support2.push_back(support * support);
    index.push_back(j);
  }
  std::size_t size() const { return index.size(); }
  // r2[c] = |p - candidate c|^2 for every candidate; with `wrap`, of the nearest image
  // (candidates at absolute positions, a group too wide for relative ones).
  void distances_from(const Vec3& p, const Box* wrap = nullptr) {
    const std::size_t n = size();
    r2.resize(n);
    const double* __restrict cx = x.data();
    const double* __restrict cy = y.data();
    const double* __restrict cz = z.data();
    double* __restrict out = r2.data();
    if (wrap) {
      for (std::size_t c = 0; c < n; ++c) out[c] = norm2(wrap->nearest_image(p - Vec3{cx[c], cy[c], cz[c]}));
      return;
    }
    for (std::size_t c = 0; c < n; ++c) {
      const double dx = p.x - cx[c], dy = p.y - cy[c], dz = p.z - cz[c];
      out[c] = dx * dx + dy * dy + dz * dz;
    }
  }
  // The places c (in order) with r2[c] < limit2: the density's neighbours.
  std::span<const std::uint32_t> closer_than(double limit2) { return select(limit2, nullptr); }
  // The places c with r2[c] < max(support_i2, H_c^2): the force's pairs.
  std::span<const std::uint32_t> within_either_support(double support_i2) {
    return select(support_i2, support2.data());
  }

 private:
  // Compacts the places c with r2[c] < max(limit2, column_limit2[c]) (limit2 alone without
  // a column) without a branch: a filter that branches mispredicts often, as the eighth to
  // fifth of the candidates that pass lie scattered. With AVX-512, eight places a step
  // (compare, compress-store); the same selection either way.
  std::span<const std::uint32_t> select(double limit2, const double* column_limit2) {
    const std::size_t n = size();
    if (selected.size() < n) selected.resize(n);
    const double* __restrict d2 = r2.data();
    std::uint32_t* __restrict out = selected.data();
    std::size_t count = 0, c = 0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
    const __m512d own = _mm512_set1_pd(limit2);
    const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (; c + 8 <= n; c += 8) {
      const __m512d distance2 = _mm512_loadu_pd(d2 + c);
      __mmask8 inside = _mm512_cmp_pd_mask(distance2, own, _CMP_LT_OQ);
      if (column_limit2) inside |= _mm512_cmp_pd_mask(distance2, _mm512_loadu_pd(column_limit2 + c), _CMP_LT_OQ);
      const __m256i places = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(c)), step);
      _mm256_mask_compressstoreu_epi32(out + count, inside, places);
      count += static_cast<std::size_t>(__builtin_popcount(inside));
    }
#endif
    for (; c < n; ++c) {
      out[count] = static_cast<std::uint32_t>(c);
      count += d2[c] < (column_limit2 ? std::max(limit2, column_limit2[c]) : limit2);
    }
    return {selected.data(), count};
  }
  std::vector<std::uint32_t> selected;  // the last selection
};

constexpr double kCandidateFactor = 1.1;  // candidates are gathered this far beyond H

// Whether positions taken relative to a group's centre (one nearest image per candidate)
// give every pair's true nearest-image separation: the group's extent plus the reach
// must stay below half the box along each periodic axis.
bool fits_nearest_image(const Box& box, const TreeNode& group, double reach) {
  if (!box.periodic) return true;
  for (int k = 0; k < box.dimensions; ++k)
    if (group.hi[k] - group.lo[k] + reach >= 0.5 * box.size[k]) return false;
  return true;
}

// A kernel reaching more than half a periodic box would see a neighbour twice.
bool kernel_fits_box(const Box& box, double support) {
  if (!box.periodic) return true;
  for (int k = 0; k < box.dimensions; ++k)
    if (support >= 0.5 * box.size[k]) return false;
  return true;
}

// Iterates H_i until the weighted neighbour number matches (Newton-Raphson on the kernel
// mass, bracketed; bisection when Newton leaves the bracket). `gather(radius, list)`
// fills the neighbours within a radius; `near` reaches `radius`, and is gathered again
// only when H outgrows it: to `regather_radius` if that covers H, else beyond H.
// kPressureEntropy: also the pressure sum y = sum_j m_j A_j^(1/gamma) W(r, H) and dy/dH.
template <bool kPressureEntropy, class Gather>
DensityResult converge_density(std::size_t i, const Hydro::Work& w, const Kernel& kernel, const HydroSettings& s,
                               std::vector<Neighbour>& near, double radius, double regather_radius, double coverage,
                               Gather&& gather) {
  const int d = s.dimensions;
  const double ball = unit_ball_volume(d);
  const double mass_i = w.state[i].mass;
  double H = w.support[i];
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  DensityResult out{H, 0, 1, 0, 0, false};
  const sph::ForceState& si = w.state[i];
  const double c_d = kernel.normalisation();
  double drho_dH = 0, div = 0, y = 0, dy_dH = 0;
  Vec3 curl{0, 0, 0};
  for (int iteration = 0; iteration < 100; ++iteration) {
    if (H > coverage) {  // the neighbours out there are not all here: no evaluation, ask for more
      out.support = H;
      out.uncovered = true;
      return out;
    }
    if (H > radius) {
      radius = H <= regather_radius ? regather_radius : kCandidateFactor * H;
      gather(radius, near);
    }
    // One pass gives the density, its H derivative and (for when this H is the answer)
    // the velocity divergence and curl: w(q) and w'(q) serve all of them.
    const double inv_H = 1.0 / H, norm_H = c_d * kernel.power_d(inv_H);
    double rho = 0;
    drho_dH = 0;
    y = dy_dH = 0;
    div = 0;
    curl = {0, 0, 0};
    for (const Neighbour& nb : near) {
      if (nb.r >= H) continue;
      const double q = nb.r * inv_H, shape = kernel.shape(q), slope = kernel.shape_derivative(q);
      rho += nb.mass * shape;
      drho_dH -= nb.mass * (d * shape + q * slope);
      if constexpr (kPressureEntropy) {
        const double x = nb.mass * w.state[nb.index].weight;
        y += x * shape;
        dy_dH -= x * (d * shape + q * slope);
      }
      if (nb.index == i) continue;
      const Vec3 dv = si.velocity - w.state[nb.index].velocity;
      const double dW_over_r = nb.mass * slope / nb.r;  // times norm_H / H: applied below
      div -= dW_over_r * dot(dv, nb.dx);
      curl += dW_over_r * Vec3{dv.y * nb.dx.z - dv.z * nb.dx.y, dv.z * nb.dx.x - dv.x * nb.dx.z,
                               dv.x * nb.dx.y - dv.y * nb.dx.x};
    }
    rho *= norm_H;
    drho_dH *= norm_H * inv_H;
    div *= norm_H * inv_H;
    curl *= norm_H * inv_H;
    const double H_d = kernel.power_d(H);
    const double volume = ball * H_d;
    const double n_eff = volume * rho / mass_i;
    out.support = H;
    out.density = rho;
    if (std::abs(n_eff - s.neighbours) <= s.neighbour_deviation) {
      out.converged = true;
      break;
    }
    if (n_eff < s.neighbours) lo = H;
    else hi = H;
    const double g = volume * rho - s.neighbours * mass_i;
    const double dg = ball * H_d * (d * inv_H * rho + drho_dH);
    double next = dg > 0 ? H - g / dg : -1;
    // Newton from a poor guess can leap far (a kernel 4 times too wide gathers 64 times the
    // neighbours); a step changes H by at most a factor 2, and stays inside the bracket.
    next = std::clamp(next, 0.5 * H, 2.0 * H);
    if (!(next > lo && next < hi)) next = std::isfinite(hi) ? (lo > 0 ? 0.5 * (lo + hi) : 0.5 * hi) : 2.0 * H;
    H = next;
  }
  if (!out.converged) return out;
  out.grad_h = 1.0 / (1.0 + out.support / (d * out.density) * drho_dH);
  if constexpr (kPressureEntropy) {
    // The pass that converged left y and dy/dH unnormalised, as rho and drho/dH were.
    const double norm_H = c_d * kernel.power_d(1.0 / out.support);
    out.eos_density = y * norm_H / si.weight;
    out.weight_correction =
        sph::pressure_entropy_correction(out.support, out.grad_h, dy_dH * norm_H / out.support, out.density, d);
  }
  out.div_v = div / out.density;
  out.curl_v = norm(curl) / out.density;
  return out;
}

}  // namespace

// Densities of the flagged local gas, leaf by leaf: a leaf gathers its candidates once
// and each member filters them. Ghosts are imported with a margin; a particle whose
// kernel outgrew what its ghosts cover makes every rank import again, wider.
static void density_pass(const Communicator& comm, const HilbertMapping& mapping, const Box& box,
                         const Kernel& kernel, const HydroSettings& s, Hydro::Work& w, std::vector<char> todo,
                         std::vector<DensityResult>& results, const ParticleStore& store) {
  std::vector<double> reach(w.local);
  for (std::size_t i = 0; i < w.local; ++i) reach[i] = kReachMargin * w.support[i];
  results.assign(w.local, DensityResult{});
  CandidateSet candidates;
  std::vector<Neighbour> near;
  for (int round = 0; round < 20; ++round) {
    import_ghosts(comm, mapping, box, w, reach);
    bool local_uncovered = false;
    std::string failure;
    w.for_each_active_group(todo, Hydro::Work::kGroupSize, [&](const TreeNode& leaf, const std::vector<std::uint32_t>& members) {
      if (!failure.empty()) return;
      double radius = 0;
      for (std::uint32_t i : members) radius = std::max(radius, kCandidateFactor * w.support[i]);
      const Vec3 leaf_centre = (leaf.lo + leaf.hi) * 0.5;
      const bool relative = fits_nearest_image(box, leaf, radius);
      candidates.clear();
      w.near_box(leaf.lo, leaf.hi, radius, false, [&](std::uint32_t j) {
        candidates.add(relative ? box.nearest_image(w.positions[j] - leaf_centre) : w.positions[j], j,
                       w.state[j].mass, w.support[j]);
      });
      for (std::uint32_t i : members) {
        const Vec3 centre = w.positions[i];
        const Vec3 offset = relative ? box.nearest_image(centre - leaf_centre) : centre;
        auto gather = [&](double r_max, std::vector<Neighbour>& list) {
          list.clear();
          const double r2_max = r_max * r_max;
          auto add_if_within = [&](std::uint32_t j) {  // by the nearest image, from absolute positions
            const Vec3 dx = box.nearest_image(centre - w.positions[j]);
            const double r2 = norm2(dx);
            if (r2 < r2_max) list.push_back({j, std::sqrt(r2), w.state[j].mass, dx});
          };
          if (r_max <= radius) {
            if (relative) {
              candidates.distances_from(offset);
              const std::span<const std::uint32_t> inside = candidates.closer_than(r2_max);
              list.resize(inside.size());
              Neighbour* __restrict out = list.data();
              for (std::size_t k = 0; k < inside.size(); ++k) {
                const std::uint32_t c = inside[k];
                out[k] = {candidates.index[c], std::sqrt(candidates.r2[c]), candidates.mass[c],
                          Vec3{offset.x - candidates.x[c], offset.y - candidates.y[c], offset.z - candidates.z[c]}};
              }
            } else {
              for (std::uint32_t j : candidates.index) add_if_within(j);
            }
          } else {
            w.near_box(centre, centre, r_max, false, add_if_within);
          }
        };
        // The first list reaches the first H only: most particles converge there, and that
        // pass then skips no neighbour (no mispredicted branch). A larger H gathers to
        // kCandidateFactor times the first H or more, the list the sums saw before.
        gather(w.support[i], near);
        // On one rank every neighbour is here; on more, up to the region's reach.
        const double coverage = comm.size() > 1 && !w.regions.empty() ? w.regions[w.region_of[i]].reach
                                                                       : std::numeric_limits<double>::infinity();
        const double own_radius = w.support[i], regather_radius = kCandidateFactor * w.support[i];
        DensityResult r =
            s.pressure_entropy()
                ? converge_density<true>(i, w, kernel, s, near, own_radius, regather_radius, coverage, gather)
                : converge_density<false>(i, w, kernel, s, near, own_radius, regather_radius, coverage, gather);
        if (r.uncovered) {
          // Widen this region's reach and start again after a wider import, from the same
          // H: the particle then follows the path it would take on one rank.
          reach[i] = kReachMargin * r.support;
          local_uncovered = true;
          continue;
        }
        if (r.converged && !kernel_fits_box(box, r.support)) {
          auto ids = store.get<std::uint64_t>(store.core().id);
          failure = format("gas particle ID %llu at (%g, %g, %g): the kernel (H = %g) is wider than half the periodic "
                           "box along an axis, so a neighbour would count with several images; use more particles, "
                           "a wider box or a smaller DesNumNgb",
                           static_cast<unsigned long long>(ids[i]), centre.x, centre.y, centre.z, r.support);
          return;
        }
        if (!r.converged) {
          auto ids = store.get<std::uint64_t>(store.core().id);
          failure = format("smoothing length of gas particle ID %llu at (%g, %g, %g) did not converge (H = %g, "
                           "rho = %g); check DesNumNgb / MaxNumNgbDeviation and the ICs",
                           static_cast<unsigned long long>(ids[i]), centre.x, centre.y, centre.z, r.support,
                           r.density);
          return;
        }
        results[i] = r;
        todo[i] = 0;
      }
    });
    if (std::string first = comm.first_nonempty(failure); !first.empty()) throw NumericalError(first);
    if (!comm.any(local_uncovered)) return;
  }
  throw NumericalError("smoothing lengths keep outgrowing the imported ghosts; the gas distribution is too sparse "
                       "for DesNumNgb on this many ranks");
}

void Hydro::start(ParticleStore& store, const HilbertMapping& mapping, const Timeline& timeline, Ticks now,
                  double initial_energy, bool ics_hold_entropy) {
  Work& w = *work_;
  const sph::Expansion e = expansion_at(timeline, timeline.time(now), settings_.gamma);
  expansion_a_ = e.a;
  fill_local_state(store, fields_, settings_, kernel_, timeline, timeline.time(now), w);
  w.local_tree.build(std::span<const Vec3>(w.positions.data(), w.local), mapping, box_);
  auto H = store.get<double>(fields_.smoothing_length);
  guess_smoothing_lengths(H, w.local_tree, settings_.neighbours, settings_.dimensions);
  for (std::size_t i = 0; i < w.local; ++i) w.support[i] = w.state[i].support = H[i];
  std::vector<DensityResult> results;
  density_pass(comm_, mapping, box_, kernel_, settings_, w, std::vector<char>(w.local, 1), results, store);
  auto rho = store.get<double>(fields_.density);
  auto A = store.get<double>(fields_.entropy);
  auto rate = store.get<double>(fields_.entropy_rate);
  auto u = store.get<double>(store.core().internal_energy);
  auto alpha = store.get<double>(fields_.alpha);
  auto grad_h = store.get<double>(fields_.grad_h);
  auto div_v = store.get<double>(fields_.div_v);
  auto curl_v = store.get<double>(fields_.curl_v);
  const bool entropy_given = ics_hold_entropy && !(initial_energy > 0);
  for (std::size_t i = 0; i < w.local; ++i) {
    const DensityResult& r = results[i];
    H[i] = r.support;
    rho[i] = r.density;
    grad_h[i] = r.grad_h;
    div_v[i] = r.div_v;
    curl_v[i] = r.curl_v;
    // u (ICs, InitGasTemp, MinEgySpec) is physical: A of the physical density.
    const double rho_term = std::pow(rho[i] * e.density_to_physical, settings_.gamma - 1);
    if (entropy_given) {
      A[i] = u[i];
      u[i] = A[i] * rho_term / (settings_.gamma - 1);
    } else if (initial_energy > 0) {
      u[i] = initial_energy;
    }
    // A given is kept as it is (bit for bit) unless MinEgySpec raises its u.
    if (!entropy_given || u[i] < settings_.min_energy) {
      u[i] = std::max(u[i], settings_.min_energy);
      A[i] = (settings_.gamma - 1) * u[i] / rho_term;
    }
    rate[i] = 0;
    // The Cullen & Dehnen switch starts low and rises where the flow converges.
    alpha[i] = settings_.viscosity_switch == ViscositySwitch::CullenDehnen ? settings_.viscosity_alpha_min
                                                                             : settings_.viscosity_alpha;
  }
  if (settings_.pressure_entropy()) start_pressure_entropy(store, mapping, timeline, now, entropy_given);
}

// Pressure-entropy: u = A rho_bar^(gamma-1) / (gamma-1) with rho_bar from the others' A, so
// the ICs' u give A only through a fixed point. Each pass sets A_i from rho_bar of the last
// A; the error contracts by about (gamma-1)/gamma per pass (a uniform region's rho_bar does
// not depend on A at all), so a few passes reach round-off where the ICs are smooth. An A
// given by the ICs needs one pass only, for rho_bar and F.
void Hydro::start_pressure_entropy(ParticleStore& store, const HilbertMapping& mapping, const Timeline& timeline,
                                   Ticks now, bool entropy_given) {
  Work& w = *work_;
  const double gamma = settings_.gamma, time = timeline.time(now);
  auto u = store.get<double>(store.core().internal_energy);
  auto A = store.get<double>(fields_.entropy);
  auto H = store.get<double>(fields_.smoothing_length);
  auto eos_rho = store.get<double>(fields_.eos_density);
  auto correction = store.get<double>(fields_.weight_correction);
  std::vector<DensityResult> results;
  constexpr int kMaxPasses = 60;
  constexpr double kTolerance = 1e-10;  // largest relative change of A in the last pass
  double change = 0;
  int updates = 0;
  // Every pass measures rho_bar and F of the current A; the last one, those of the final A.
  for (bool done = entropy_given;; ++updates) {
    fill_local_state(store, fields_, settings_, kernel_, timeline, time, w);
    density_pass(comm_, mapping, box_, kernel_, settings_, w, std::vector<char>(w.local, 1), results, store);
    for (std::size_t i = 0; i < w.local; ++i) {
      eos_rho[i] = results[i].eos_density;
      correction[i] = results[i].weight_correction;
      H[i] = results[i].support;
    }
    if (done) break;
    change = 0;
    for (std::size_t i = 0; i < w.local; ++i) {
      const double next = (gamma - 1) * u[i] / std::pow(eos_rho[i], gamma - 1);
      change = std::max(change, std::abs(next - A[i]) / A[i]);
      A[i] = next;
    }
    change = comm_.max(change);
    done = change < kTolerance || updates + 1 == kMaxPasses;
  }
  if (entropy_given) {
    for (std::size_t i = 0; i < w.local; ++i) u[i] = A[i] * std::pow(eos_rho[i], gamma - 1) / (gamma - 1);
    log::info("pressure-entropy start: A as given by the ICs (Flag_Entropy_ICs 1)");
    return;
  }
  log::info(format("pressure-entropy start: A from the ICs' u in %d passes (last relative change %.1e)", updates,
                   change));
}

// ---------------------------------------------------------------- forces

void Hydro::compute(ParticleStore& store, std::span<const std::size_t> active, const HilbertMapping& mapping,
                    const Timeline& timeline, Ticks now, double* density_seconds, double* force_seconds) {
  Work& w = *work_;
  const double time = timeline.time(now);
  const sph::Expansion e = expansion_at(timeline, time, settings_.gamma);
  expansion_a_ = e.a;
  double t0 = PhaseTimers::now();
  fill_local_state(store, fields_, settings_, kernel_, timeline, time, w);
  w.local_tree.build(std::span<const Vec3>(w.positions.data(), w.local), mapping, box_);
  std::vector<char> is_active(w.local, 0);
  for (std::size_t i : active) is_active[i] = 1;
  std::vector<DensityResult> results;
  density_pass(comm_, mapping, box_, kernel_, settings_, w, is_active, results, store);
  auto H = store.get<double>(fields_.smoothing_length);
  auto rho = store.get<double>(fields_.density);
  auto grad_h = store.get<double>(fields_.grad_h);
  auto div_v = store.get<double>(fields_.div_v);
  auto curl_v = store.get<double>(fields_.curl_v);
  auto alpha = store.get<double>(fields_.alpha);
  auto signal = store.get<double>(fields_.signal_speed);
  auto bins = store.get<std::int32_t>(store.core().time_bin);
  for (std::size_t i : active) {
    const DensityResult& r = results[i];
    if (settings_.viscosity_switch == ViscositySwitch::CullenDehnen) {
      // The step that just ended is how long ago div v was last measured. Physical units
      // throughout (cosmic time, peculiar div and curl, physical H; the old divergence
      // with the a of its own time), as the Balsara switch.
      const bool stepped = bins[i] < kMaxTimeBin;
      const double dt = stepped ? timeline.step_duration(bins[i], now) : 0.0;
      const double a_old = stepped ? timeline.time(now - Timeline::step_ticks(bins[i])) : e.a;
      const double old_rate_to_physical = settings_.comoving ? 1 / (a_old * a_old) : 1.0;
      alpha[i] = sph::cullen_dehnen_alpha(alpha[i], div_v[i] * old_rate_to_physical, r.div_v * e.rate_to_physical,
                                          r.curl_v * e.rate_to_physical, w.state[i].sound_speed, signal[i],
                                          r.support * e.a, dt, settings_.viscosity_alpha,
                                          settings_.viscosity_alpha_min);
    }
    H[i] = r.support;
    rho[i] = r.density;
    grad_h[i] = r.grad_h;
    div_v[i] = r.div_v;
    curl_v[i] = r.curl_v;
  }
  if (settings_.pressure_entropy()) {
    auto eos_rho = store.get<double>(fields_.eos_density);
    auto correction = store.get<double>(fields_.weight_correction);
    for (std::size_t i : active) {
      eos_rho[i] = results[i].eos_density;
      correction[i] = results[i].weight_correction;
    }
  }
  double t1 = PhaseTimers::now();
  if (density_seconds) *density_seconds += t1 - t0;

  // Ghosts again, now with the new H, density and pressure of every particle.
  fill_local_state(store, fields_, settings_, kernel_, timeline, time, w);
  std::vector<double> reach(w.support.begin(), w.support.begin() + static_cast<std::ptrdiff_t>(w.local));
  import_ghosts(comm_, mapping, box_, w, reach);

  auto acc = store.get<Vec3>(store.core().acceleration);
  // Comoving runs: the hydro acceleration has a kick factor of its own.
  Vec3* hydro_acc = settings_.comoving ? store.get<Vec3>(fields_.hydro_acceleration).data() : nullptr;
  auto rate = store.get<double>(fields_.entropy_rate);
  w.min_neighbour_bin.assign(w.local, kMaxTimeBin);
  w.pair_particles.clear();
  w.pair_offsets.assign(1, 0);
  w.pair_neighbours.clear();
  // The modules' per-pair values (pair_list()), from the r and dW the pair force uses.
  const bool pair_geometry = keep_pair_geometry_;
  w.pair_separation.clear();
  w.pair_gradient.clear();
  const double gamma = settings_.gamma;
  const bool pressure_entropy = settings_.pressure_entropy();
  const double* eos_rho = store.get<double>(fields_.thermo_density()).data();
  // dA/du of the rows' particles, for the modules (pair_list()).
  if (pressure_entropy) w.entropy_per_energy.assign(w.local, 0.0);
  double* entropy_per_energy = w.entropy_per_energy.data();
  const double self_shape = kernel_.shape(0);
  // Per leaf: the states of every particle within reach, copied next to each other with
  // positions relative to the leaf's centre (SWIFT's cell cache idea), then each member
  // runs over them.
  std::vector<sph::ForceState> cache;
  CandidateSet near;
  w.for_each_active_group(is_active, Hydro::Work::kGroupSize, [&](const TreeNode& leaf, const std::vector<std::uint32_t>& members) {
    double radius = 0;
    for (std::uint32_t i : members) radius = std::max(radius, w.support[i]);
    const Vec3 leaf_centre = (leaf.lo + leaf.hi) * 0.5;
    cache.clear();
    near.clear();
    // Symmetric reach: a neighbour's own H may exceed the members' (as far as the tree
    // says); the relative positions need the group plus that reach inside half the box.
    double widest = radius;
    w.near_box(leaf.lo, leaf.hi, radius, true, [&](std::uint32_t j) {
      widest = std::max(widest, w.support[j]);
      cache.push_back(w.state[j]);
      near.add(w.positions[j], j, w.state[j].mass, w.support[j]);
    });
    const bool relative = fits_nearest_image(box_, leaf, widest);
    for (std::size_t c = 0; c < cache.size(); ++c) {
      const Vec3 p = relative ? box_.nearest_image(w.positions[near.index[c]] - leaf_centre) : w.positions[near.index[c]];
      cache[c].position = p;
      near.x[c] = p.x;
      near.y[c] = p.y;
      near.z[c] = p.z;
    }
    for (std::uint32_t i : members) {
      sph::ForceState si = w.state[i];
      if (relative) si.position = box_.nearest_image(si.position - leaf_centre);
      // dA/du: (gamma-1) / rho^(gamma-1), or in pressure-entropy runs that of the total
      // energy, applied after the sum (below).
      const double gamma_factor =
          pressure_entropy ? e.entropy_rate : (gamma - 1) / std::pow(eos_rho[i], gamma - 1) * e.entropy_rate;
      // Pressure-entropy: S_i = sum_j m_j a_j y_j^(gamma-2) W(r_ij, H_j), self included.
      double scatter = pressure_entropy ? si.mass * si.pressure_term * si.gradient_norm * si.support * self_shape : 0.0;
      const double support_i2 = si.support * si.support;
      Vec3 a{0, 0, 0};
      double dA = 0, vmax = 0;
      int min_bin = kMaxTimeBin;
      near.distances_from(si.position, relative ? nullptr : &box_);
      for (const std::uint32_t c : near.within_either_support(support_i2)) {
        const sph::ForceState& sj = cache[c];
        const std::uint32_t j = near.index[c];
        if (j == i) continue;
        const Vec3 dx = relative ? si.position - sj.position : box_.nearest_image(si.position - sj.position);
        const double r = std::sqrt(near.r2[c]);
        const double dW_i = r < si.support ? si.gradient_norm * kernel_.shape_derivative(r * si.inv_support) : 0.0;
        const double dW_j = r < sj.support ? sj.gradient_norm * kernel_.shape_derivative(r * sj.inv_support) : 0.0;
        const sph::PairForce f = sph::pair_force(si, sj, dx, r, dW_i, dW_j, gamma_factor, e);
        if (pressure_entropy && r < sj.support)
          scatter += sj.mass * sj.pressure_term * sj.gradient_norm * sj.support * kernel_.shape(r * sj.inv_support);
        a += f.acceleration;
        dA += f.entropy_rate;
        vmax = std::max(vmax, f.signal_speed);
        min_bin = std::min(min_bin, w.bin[j]);
        w.pair_neighbours.push_back(j);
        if (pair_geometry) {
          w.pair_separation.push_back(r);
          w.pair_gradient.push_back(r > 0 ? 0.5 * (dW_i + dW_j) / r : 0.0);
        }
      }
      w.pair_particles.push_back(i);
      w.pair_offsets.push_back(static_cast<std::uint32_t>(w.pair_neighbours.size()));
      if (hydro_acc) hydro_acc[i] = a;
      else acc[i] += a;
      if (pressure_entropy) {
        entropy_per_energy[i] = sph::pressure_entropy_energy_derivative(si.weight, si.weight * eos_rho[i], scatter, gamma);
        dA *= entropy_per_energy[i];
      }
      rate[i] = dA;
      signal[i] = std::max(vmax, 2 * si.sound_speed);
      w.min_neighbour_bin[i] = min_bin;
    }
  });
  // Numerical failure is reported, never clamped silently.
  std::string failure;
  auto ids = store.get<std::uint64_t>(store.core().id);
  for (std::size_t i : active)
    if (!std::isfinite(acc[i].x + acc[i].y + acc[i].z + rate[i]) || !(rho[i] > 0) ||
        (hydro_acc && !std::isfinite(hydro_acc[i].x + hydro_acc[i].y + hydro_acc[i].z))) {
      failure = format("gas particle ID %llu: non-finite force or density (rho = %g, H = %g, P = %g, A = %g, "
                       "dA/dt = %g, a = (%g, %g, %g))",
                       static_cast<unsigned long long>(ids[i]), rho[i], H[i], w.state[i].pressure,
                       store.get<double>(fields_.entropy)[i], rate[i], acc[i].x, acc[i].y, acc[i].z);
      break;
    }
  if (std::string first = comm_.first_nonempty(failure); !first.empty()) throw NumericalError(first);
  if (force_seconds) *force_seconds += PhaseTimers::now() - t1;
}

Hydro::PairListView Hydro::pair_list() {
  Work& w = *work_;
  if (!keep_pair_geometry_)
    throw std::logic_error("Hydro::pair_list(): keep_pair_geometry() was not called before the force loop");
  if (!w.columns_ready) {
    const std::size_t n = w.state.size();
    w.mass.resize(n);
    w.density.resize(n);
    w.support_column.resize(n);
    w.pressure.resize(n);
    w.eos_density.resize(settings_.pressure_entropy() ? n : 0);
    for (std::size_t k = 0; k < n; ++k) {
      w.mass[k] = w.state[k].mass;
      w.density[k] = w.state[k].density;
      w.support_column[k] = w.state[k].support;
      w.pressure[k] = w.state[k].pressure;
    }
    if (!settings_.pressure_entropy()) {  // pressure-entropy runs: set by the force loop
      w.entropy_per_energy.resize(w.local);
      for (std::size_t k = 0; k < w.local; ++k)
        w.entropy_per_energy[k] = (settings_.gamma - 1) / std::pow(w.state[k].density, settings_.gamma - 1);
    }
    // rho_bar = (P / A)^(1/gamma) = P^(1/gamma) / weight: what a ghost's state carries.
    for (std::size_t k = 0; k < w.eos_density.size(); ++k)
      w.eos_density[k] = std::pow(w.state[k].pressure, 1 / settings_.gamma) / w.state[k].weight;
    w.columns_ready = true;
  }
  PairListView v;
  v.local = w.local;
  v.ghosts = w.state.size() - w.local;
  v.particles = w.pair_particles;
  v.offsets = w.pair_offsets;
  v.neighbours = w.pair_neighbours;
  v.positions = w.positions;
  v.mass = w.mass;
  v.density = w.density;
  v.support = w.support_column;
  v.pressure = w.pressure;
  v.eos_density = settings_.pressure_entropy() ? std::span<const double>(w.eos_density) : v.density;
  v.entropy_per_energy = w.entropy_per_energy;
  v.separation = w.pair_separation;
  v.mean_gradient_over_r = w.pair_gradient;
  return v;
}

void Hydro::refresh_ghosts(std::span<double> values) const {
  const Work& w = *work_;
  if (comm_.size() == 1) return;
  // The owners send in the order of the last import, so ghost g receives record g.
  auto bytes = send_ghost_records(comm_, w.ghost_destinations, sizeof(double),
                                  [&](std::uint32_t i, std::byte* out) { std::memcpy(out, &values[i], sizeof(double)); });
  const std::size_t ghosts = bytes.size() / sizeof(double);
  if (values.size() < w.local + ghosts) throw std::logic_error("Hydro::refresh_ghosts: values shorter than the work set");
  std::memcpy(values.data() + w.local, bytes.data(), bytes.size());
}

double Hydro::courant_step(const ParticleStore& store, std::size_t i) const {
  auto H = store.get<double>(fields_.smoothing_length);
  auto signal = store.get<double>(fields_.signal_speed);
  // GADGET's Courant condition with H the support radius: dt = 2 C H / v_sig, physical H
  // (a H_c, GADGET-2 timestep.c) and the physical signal speed: a step in cosmic time.
  return signal[i] > 0 ? 2 * settings_.courant * H[i] * expansion_a_ / signal[i]
                       : std::numeric_limits<double>::infinity();
}

int Hydro::max_bin(std::size_t i) const {
  if (!settings_.limiter || i >= work_->min_neighbour_bin.size()) return kMaxTimeBin;
  return std::min(kMaxTimeBin, work_->min_neighbour_bin[i] + 2);
}

void Hydro::wake_neighbours(ParticleStore& store, const Timeline& timeline, Ticks now) {
  if (!settings_.limiter) return;
  Work& w = *work_;
  auto bins = store.get<std::int32_t>(store.core().time_bin);
  auto ends = store.get<std::int64_t>(store.core().step_end);
  auto vticks = store.get<std::int64_t>(store.core().velocity_ticks);
  auto vel = store.get<Vec3>(store.core().velocity);
  auto acc = store.get<Vec3>(store.core().acceleration);
  auto A = store.get<double>(fields_.entropy);
  auto rate = store.get<double>(fields_.entropy_rate);
  Vec3* hydro_acc = settings_.comoving ? store.get<Vec3>(fields_.hydro_acceleration).data() : nullptr;
  // The step of j is cut short to end at the first sync point of the allowed bin. Its
  // first half-kick reached the middle of the old step; the part beyond the middle of the
  // shortened step is taken back with the same (old) acceleration and entropy rate, so the
  // closing half-kick at the new end spans a positive interval (Durier & Dalla Vecchia 2012).
  auto wake = [&](std::size_t j, int allowed) {
    if (bins[j] <= allowed || ends[j] <= now) return;
    const Ticks step = Timeline::step_ticks(allowed);
    const Ticks end = (now / step + 1) * step;
    if (end >= ends[j]) return;
    const Ticks begin = vticks[j] - Timeline::step_ticks(bins[j] - 1);
    const Ticks middle = begin + (end - begin) / 2;
    const double t_old = timeline.time(vticks[j]), t_new = timeline.time(middle);
    vel[j] += acc[j] * timeline.kick_factor(t_old, t_new);
    if (hydro_acc) vel[j] += hydro_acc[j] * timeline.hydro_kick_factor(t_old, t_new, settings_.gamma);
    A[j] += rate[j] * timeline.cosmic_interval(t_old, t_new);
    vticks[j] = middle;
    ends[j] = end;
    bins[j] = allowed;
  };
  // (owner index, allowed bin) for ghosts, per owner rank.
  struct Message {
    std::uint32_t index;
    std::int32_t allowed;
  };
  std::vector<std::vector<Message>> messages(comm_.size());
  // A row whose allowed bin is no smaller than every gas particle's bin wakes nobody.
  std::int32_t largest_bin = 0;
  for (std::size_t j = 0; j < w.local; ++j) largest_bin = std::max(largest_bin, bins[j]);
  largest_bin = comm_.max(largest_bin);
  for (std::size_t k = 0; k < w.pair_particles.size(); ++k) {
    const int allowed = bins[w.pair_particles[k]] + 2;
    if (allowed >= largest_bin) continue;
    for (std::uint32_t q = w.pair_offsets[k]; q < w.pair_offsets[k + 1]; ++q) {
      const std::uint32_t j = w.pair_neighbours[q];
      if (j < w.local) wake(j, allowed);
      else messages[w.ghost_owner[j - w.local]].push_back({w.ghost_index[j - w.local], allowed});
    }
  }
  if (comm_.size() == 1) return;
  std::vector<std::size_t> counts(comm_.size());
  std::vector<std::byte> send;
  for (int r = 0; r < comm_.size(); ++r) {
    counts[r] = messages[r].size() * sizeof(Message);
    const auto* bytes = reinterpret_cast<const std::byte*>(messages[r].data());
    send.insert(send.end(), bytes, bytes + counts[r]);
  }
  std::vector<std::size_t> received_counts;
  auto received = comm_.all_to_all_bytes(send, counts, received_counts);
  for (std::size_t k = 0; k < received.size() / sizeof(Message); ++k) {
    Message m;
    std::memcpy(&m, received.data() + k * sizeof(Message), sizeof m);
    wake(m.index, m.allowed);
  }
}

// ---------------------------------------------------------------- integration and output

void Hydro::kick(ParticleStore& store, std::size_t i, const Timeline& timeline, double t0, double t1) const {
  auto A = store.get<double>(fields_.entropy);
  auto rate = store.get<double>(fields_.entropy_rate);
  A[i] += rate[i] * timeline.cosmic_interval(t0, t1);
  if (settings_.comoving) {
    auto vel = store.get<Vec3>(store.core().velocity);
    vel[i] += store.get<Vec3>(fields_.hydro_acceleration)[i] * timeline.hydro_kick_factor(t0, t1, settings_.gamma);
  }
  if (settings_.min_energy > 0) {  // MinEgySpec: the floor the user asked for (physical u)
    // The density is that of the last force computation, at the scale factor kept then.
    const double a = expansion_a_;
    const double to_physical = settings_.comoving ? 1 / (a * a * a) : 1.0;
    const double floor = settings_.min_energy * (settings_.gamma - 1) /
                         std::pow(eos_density(store, i) * to_physical, settings_.gamma - 1);
    A[i] = std::max(A[i], floor);
  }
}

Vec3 Hydro::physical_hydro_acceleration(const ParticleStore& store, std::size_t i, double a) const {
  if (!settings_.comoving) return {0, 0, 0};
  return store.get<Vec3>(fields_.hydro_acceleration)[i] * std::pow(a, 2 - 3 * settings_.gamma);
}

void Hydro::drift(ParticleStore& store, double dt) const {
  auto rho = store.get<double>(fields_.density);
  auto H = store.get<double>(fields_.smoothing_length);
  auto div_v = store.get<double>(fields_.div_v);
  double* eos_rho = settings_.pressure_entropy() ? store.get<double>(fields_.eos_density).data() : nullptr;
  const double inv_d = 1.0 / settings_.dimensions;
  for (std::size_t i = 0; i < store.gas_count(); ++i) {
    const double x = div_v[i] * dt;
    const double compression = std::exp(-x);
    rho[i] *= compression;
    if (eos_rho) eos_rho[i] *= compression;  // rho_bar follows the flow as rho does
    H[i] *= std::exp(x * inv_d);
  }
}

double Hydro::eos_density(const ParticleStore& store, std::size_t i) const {
  return store.get<double>(fields_.thermo_density())[i];
}

void Hydro::prepare_output(ParticleStore& store, const Timeline& timeline, double time,
                           std::vector<double>& entropy_out) const {
  auto rho = store.get<double>(fields_.thermo_density());
  auto u = store.get<double>(store.core().internal_energy);
  auto P = store.get<double>(fields_.pressure);
  entropy_out.resize(store.gas_count());
  // Comoving: P_c / rho_c = a^(3 gamma - 3) P / rho, so u = P_c / ((gamma-1) rho_c) a^(3 - 3 gamma).
  const double to_physical_energy = settings_.comoving ? std::pow(time, 3 - 3 * settings_.gamma) : 1.0;
  for (std::size_t i = 0; i < store.gas_count(); ++i) {
    const double A = predicted_entropy(store, fields_, timeline, i, time);
    entropy_out[i] = A;
    P[i] = A * std::pow(rho[i], settings_.gamma);
    u[i] = P[i] / ((settings_.gamma - 1) * rho[i]) * to_physical_energy;
  }
}

double Hydro::thermal_energy(const ParticleStore& store, const Timeline& timeline, double time) const {
  auto rho = store.get<double>(fields_.thermo_density());
  auto mass = store.get<double>(store.core().mass);
  const double to_physical = settings_.comoving ? 1 / (time * time * time) : 1.0;
  double e = 0;
  for (std::size_t i = 0; i < store.gas_count(); ++i)
    e += mass[i] * predicted_entropy(store, fields_, timeline, i, time) *
         std::pow(rho[i] * to_physical, settings_.gamma - 1) / (settings_.gamma - 1);
  return e;
}

}  // namespace virial
