#include "test_support.hpp"

#include <cmath>
#include <unistd.h>

namespace virial::testing {

std::string scratch_dir(const Communicator& comm, const std::string& label) {
  std::string dir;
  if (comm.is_root()) {
    dir = "/tmp/virial_test_" + label + "_" + std::to_string(::getpid());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  dir = comm.broadcast(dir);
  comm.barrier();
  return dir;
}

namespace {
// A reproducible hash of (id, salt) into [0, 1).
double unit_hash(std::uint64_t id, std::uint64_t salt) {
  std::uint64_t x = id * 0x9E3779B97F4A7C15ull + salt * 0xBF58476D1CE4E5B9ull;
  x ^= x >> 31;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 29;
  return static_cast<double>(x >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace

Vec3 cloud_position(std::uint64_t id) {
  // Half the particles in three tight clumps, half uniform: a clustered distribution.
  if (unit_hash(id, 1) < 0.5) return {unit_hash(id, 2), unit_hash(id, 3), unit_hash(id, 4)};
  const Vec3 centres[3] = {{0.2, 0.3, 0.7}, {0.8, 0.75, 0.25}, {0.5, 0.5, 0.5}};
  const Vec3& c = centres[static_cast<int>(unit_hash(id, 5) * 3)];
  const double r = 0.02 * unit_hash(id, 6);
  return {c.x + r * (unit_hash(id, 7) - 0.5), c.y + r * (unit_hash(id, 8) - 0.5), c.z + r * (unit_hash(id, 9) - 0.5)};
}
Vec3 cloud_velocity(std::uint64_t id) { return {unit_hash(id, 10) - 0.5, unit_hash(id, 11) - 0.5, unit_hash(id, 12) - 0.5}; }
double cloud_mass(std::uint64_t id) { return 0.5 + unit_hash(id, 13); }
int cloud_type(std::uint64_t id) {
  double h = unit_hash(id, 14);
  return h < 0.5 ? 0 : (h < 0.8 ? 1 : 4);
}
double cloud_energy(std::uint64_t id) { return 1 + unit_hash(id, 15); }

void fill_cloud(const Communicator& comm, ParticleStore& store, std::uint64_t total) {
  const std::uint64_t weight_sum = static_cast<std::uint64_t>(comm.size()) * (comm.size() + 1) / 2;
  const std::uint64_t before = total * (static_cast<std::uint64_t>(comm.rank()) * (comm.rank() + 1) / 2) / weight_sum;
  const std::uint64_t after = total * (static_cast<std::uint64_t>(comm.rank() + 1) * (comm.rank() + 2) / 2) / weight_sum;
  std::vector<std::uint64_t> gas_ids, other_ids;
  for (std::uint64_t k = before; k < after; ++k) {
    std::uint64_t id = 5 * k + 3;
    (cloud_type(id) == 0 ? gas_ids : other_ids).push_back(id);
  }
  store.resize(gas_ids.size(), gas_ids.size() + other_ids.size());
  const auto& core = store.core();
  auto pos = store.get<Vec3>(core.position);
  auto vel = store.get<Vec3>(core.velocity);
  auto mass = store.get<double>(core.mass);
  auto ids = store.get<std::uint64_t>(core.id);
  auto type = store.get<std::int32_t>(core.type);
  auto cost = store.get<double>(core.cost);
  auto u = store.get<double>(core.internal_energy);
  std::size_t i = 0;
  for (auto* list : {&gas_ids, &other_ids})
    for (std::uint64_t id : *list) {
      ids[i] = id;
      pos[i] = cloud_position(id);
      vel[i] = cloud_velocity(id);
      mass[i] = cloud_mass(id);
      type[i] = cloud_type(id);
      cost[i] = 1;
      if (i < store.gas_count()) u[i] = cloud_energy(id);
      ++i;
    }
}

}  // namespace virial::testing
