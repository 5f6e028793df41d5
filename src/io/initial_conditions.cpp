#include "virial/io/initial_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "ic_format.hpp"
#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"

namespace virial {

std::uint64_t InitialConditionsInfo::total_particles() const {
  return std::accumulate(total.begin(), total.end(), std::uint64_t{0});
}

bool field_applies(const FieldInfo& field, int type) {
  return (field.flags & field_flags::from_ics) && (field.scope != FieldScope::Gas || type == 0);
}

bool required_in_ics(const FieldInfo& field, int type, const InitialConditionsInfo& info) {
  return (field.flags & field_flags::required_in_ics) || (field.name == "Masses" && info.mass_table[type] == 0);
}

namespace {

std::unique_ptr<InitialConditionsFormat> make_format(IcFormat ic_format) {
  if (ic_format == IcFormat::Hdf5) return make_hdf5_ic_format();
  return make_gadget_binary_ic_format(ic_format);
}

// The files' counts against the header's totals (the first file's), and at least one particle.
void check_totals(const InitialConditionsInfo& info) {
  for (int t = 0; t < kParticleTypes; ++t) {
    std::uint64_t sum = 0;
    for (const auto& counts : info.per_file) sum += counts[t];
    if (sum != info.total[t])
      throw InputError(info.files[0] + ": the header's total of type " + std::to_string(t) + " (NumPart_Total[" +
                       std::to_string(t) + "], npartTotal in GADGET binary) is " + std::to_string(info.total[t]) +
                       " but the files hold " + std::to_string(sum) + "; the set is incomplete or inconsistent");
  }
  if (info.total_particles() == 0) throw InputError(info.files[0] + ": the ICs contain no particles");
}

InitialConditionsInfo inspect_with(InitialConditionsFormat& reader, const std::string& init_cond_file,
                                   const ParticleStore& store) {
  InitialConditionsInfo info;
  info.files = reader.resolve(init_cond_file);
  reader.inspect(info, store);
  check_totals(info);
  return info;
}

}  // namespace

std::vector<std::string> resolve_initial_conditions_files(const std::string& init_cond_file, IcFormat ic_format) {
  return make_format(ic_format)->resolve(init_cond_file);
}

InitialConditionsInfo inspect_initial_conditions(const std::string& init_cond_file, const ParticleStore& store,
                                                 IcFormat ic_format) {
  return inspect_with(*make_format(ic_format), init_cond_file, store);
}

InitialConditionsInfo read_initial_conditions(const std::string& init_cond_file, const Communicator& comm,
                                              ParticleStore& store, const Box& box, IcFormat ic_format) {
  // Every rank checks the headers (cheap) so that all of them fail alike.
  std::unique_ptr<InitialConditionsFormat> reader = make_format(ic_format);
  std::string problem;
  InitialConditionsInfo info;
  try {
    info = inspect_with(*reader, init_cond_file, store);
  } catch (const InputError& e) {
    problem = e.what();
  }
  if (std::string first = comm.first_nonempty(problem); !first.empty()) throw InputError(first);

  // This rank's share [begin, end) of each type's global index range.
  std::array<std::uint64_t, kParticleTypes> begin{}, count{};
  for (int t = 0; t < kParticleTypes; ++t) {
    std::uint64_t n = info.total[t];
    begin[t] = n * comm.rank() / comm.size();
    count[t] = n * (comm.rank() + 1) / comm.size() - begin[t];
  }
  std::uint64_t gas = count[0], all = 0;
  for (int t = 0; t < kParticleTypes; ++t) all += count[t];
  store.resize(gas, all);

  std::size_t local_offset = 0;  // where type t starts in the store
  for (int t = 0; t < kParticleTypes; ++t) {
    if (count[t] == 0) continue;
    const auto& present = info.datasets[t];
    std::uint64_t file_start = 0;
    for (std::size_t f = 0; f < info.files.size(); ++f) {
      std::uint64_t in_file = info.per_file[f][t];
      std::uint64_t lo = std::max(begin[t], file_start), hi = std::min(begin[t] + count[t], file_start + in_file);
      if (lo < hi) {
        std::size_t first_local = local_offset + (lo - begin[t]);
        for (int fid = 0; fid < store.field_count(); ++fid) {
          const FieldInfo& field = store.info(fid);
          if (!field_applies(field, t)) continue;
          std::byte* target = store.raw(fid) + first_local * element_size(field.type);
          reader->read_rows(info, f, t, field, lo - file_start, hi - lo, target);
        }
      }
      file_start += in_file;
    }
    auto type = store.get<std::int32_t>(store.core().type);
    auto mass = store.get<double>(store.core().mass);
    bool has_masses = std::find(present.begin(), present.end(), "Masses") != present.end();
    for (std::size_t i = local_offset; i < local_offset + count[t]; ++i) {
      type[i] = t;
      if (!has_masses) mass[i] = info.mass_table[t];
    }
    local_offset += count[t];
  }

  // Values: positions, velocities, masses and energies must be finite; masses and
  // energies not negative.
  const auto& core = store.core();
  auto pos = store.get<Vec3>(core.position);
  auto vel = store.get<Vec3>(core.velocity);
  auto mass = store.get<double>(core.mass);
  auto ids = store.get<std::uint64_t>(core.id);
  auto type = store.get<std::int32_t>(core.type);
  auto u = store.get<double>(core.internal_energy);
  const char* energy_name = info.flag_entropy ? "InternalEnergy (the entropy A, Flag_Entropy_ICs 1)" : "InternalEnergy";
  auto finite3 = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  for (std::size_t i = 0; i < store.size() && problem.empty(); ++i) {
    std::string what;
    if (!finite3(pos[i])) what = format("a non-finite position (%g, %g, %g)", pos[i].x, pos[i].y, pos[i].z);
    else if (!finite3(vel[i])) what = format("a non-finite velocity (%g, %g, %g)", vel[i].x, vel[i].y, vel[i].z);
    else if (!std::isfinite(mass[i]) || mass[i] < 0) what = format("mass %g (must be finite and >= 0)", mass[i]);
    else if (i < store.gas_count() && !(std::isfinite(u[i]) && u[i] >= 0))
      what = format("%s %g (must be finite and >= 0)", energy_name, u[i]);
    if (!what.empty())
      problem = format("%s: particle ID %llu (PartType%d) has %s; fix the initial conditions", init_cond_file.c_str(),
                       static_cast<unsigned long long>(ids[i]), type[i], what.c_str());
  }
  if (std::string first = comm.first_nonempty(problem); !first.empty()) throw InputError(first);
  for (auto& p : pos) p = box.wrap(p);
  for (auto& c : store.get<double>(core.cost)) c = 1.0;
  check_unique_ids(comm, store, init_cond_file);
  return info;
}

void check_unique_ids(const Communicator& comm, const ParticleStore& store, const std::string& source) {
  auto ids = store.get<std::uint64_t>(store.core().id);
  const int ranks = comm.size();
  auto owner = [ranks](std::uint64_t id) {
    return static_cast<int>((id * 0x9E3779B97F4A7C15ull >> 32) % static_cast<std::uint64_t>(ranks));
  };
  std::vector<std::size_t> counts(ranks, 0);
  for (auto id : ids) counts[owner(id)] += sizeof(std::uint64_t);
  std::vector<std::size_t> offset(ranks, 0);
  for (int r = 1; r < ranks; ++r) offset[r] = offset[r - 1] + counts[r - 1];
  std::vector<std::byte> send(ids.size() * sizeof(std::uint64_t));
  for (auto id : ids) {
    int r = owner(id);
    std::memcpy(send.data() + offset[r], &id, sizeof id);
    offset[r] += sizeof id;
  }
  std::vector<std::size_t> received_counts;
  std::vector<std::byte> received = comm.all_to_all_bytes(send, counts, received_counts);
  std::vector<std::uint64_t> mine(received.size() / sizeof(std::uint64_t));
  std::memcpy(mine.data(), received.data(), received.size());
  std::sort(mine.begin(), mine.end());
  auto dup = std::adjacent_find(mine.begin(), mine.end());
  std::string problem;
  if (dup != mine.end())
    problem = format("%s: particle ID %llu occurs more than once; ParticleIDs must be unique", source.c_str(),
                     static_cast<unsigned long long>(*dup));
  if (std::string first = comm.first_nonempty(problem); !first.empty()) throw InputError(first);
}

}  // namespace virial
