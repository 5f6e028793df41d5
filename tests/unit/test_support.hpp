// Helpers shared by the unit tests: a scratch folder every rank agrees on, and a
// deterministic particle cloud whose values are functions of the particle ID, so that
// any rank can check any particle after it has moved.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

#include "virial/core/communicator.hpp"
#include "virial/core/particles.hpp"

namespace virial::testing {

// A fresh folder under /tmp, created by rank 0, the same name on every rank.
std::string scratch_dir(const Communicator& comm, const std::string& label);

// The values particle `id` of the test cloud has.
Vec3 cloud_position(std::uint64_t id);       // in [0, 1)^3, clustered around a few centres
Vec3 cloud_velocity(std::uint64_t id);
double cloud_mass(std::uint64_t id);
int cloud_type(std::uint64_t id);            // 0 (gas), 1 or 4
double cloud_energy(std::uint64_t id);

// Fills the store with this rank's part of a cloud of `total` particles; ranks get
// deliberately unequal shares (rank r gets a share proportional to r + 1).
void fill_cloud(const Communicator& comm, ParticleStore& store, std::uint64_t total);

}  // namespace virial::testing
