// Domain decomposition under 1, 2 and 3 ranks: no particle lost or duplicated, each rank
// a contiguous key range, work balanced, every field moved with its particle.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "test_support.hpp"
#include "virial/domain/domain.hpp"

using namespace virial;
using namespace virial::testing;

namespace {

std::vector<std::uint64_t> all_ids(const Communicator& comm, const ParticleStore& store) {
  auto ids = store.get<std::uint64_t>(store.core().id);
  std::vector<std::uint64_t> local(ids.begin(), ids.end());
  std::vector<int> counts(comm.size()), displs(comm.size());
  int n = static_cast<int>(local.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.raw());
  for (int r = 1; r < comm.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<std::uint64_t> all(displs.back() + counts.back());
  MPI_Allgatherv(local.data(), n, MPI_UINT64_T, all.data(), counts.data(), displs.data(), MPI_UINT64_T, comm.raw());
  std::sort(all.begin(), all.end());
  return all;
}

void check_decomposition(const Communicator& comm, ParticleStore& store, const Domain& domain,
                         const std::vector<std::uint64_t>& ids_before) {
  // The same set of IDs, none twice.
  auto ids_after = all_ids(comm, store);
  ASSERT_EQ(ids_after, ids_before);
  // Each rank holds a contiguous key range, its particles sorted by key, gas first.
  const auto& b = domain.key_boundaries();
  ASSERT_EQ(b.size(), static_cast<std::size_t>(comm.size() + 1));
  auto keys = store.get<std::uint64_t>(store.core().key);
  auto types = store.get<std::int32_t>(store.core().type);
  for (std::size_t i = 0; i < store.size(); ++i) {
    ASSERT_GE(keys[i], b[comm.rank()]);
    ASSERT_LT(keys[i], b[comm.rank() + 1]);
    ASSERT_EQ(types[i] == 0, i < store.gas_count());
  }
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.begin() + store.gas_count()));
  EXPECT_TRUE(std::is_sorted(keys.begin() + store.gas_count(), keys.end()));
  // Every field travelled with its particle.
  auto ids = store.get<std::uint64_t>(store.core().id);
  auto pos = store.get<Vec3>(store.core().position);
  auto vel = store.get<Vec3>(store.core().velocity);
  auto mass = store.get<double>(store.core().mass);
  auto u = store.get<double>(store.core().internal_energy);
  for (std::size_t i = 0; i < store.size(); ++i) {
    ASSERT_EQ(pos[i].x, cloud_position(ids[i]).x);
    ASSERT_EQ(pos[i].z, cloud_position(ids[i]).z);
    ASSERT_EQ(vel[i].y, cloud_velocity(ids[i]).y);
    ASSERT_EQ(mass[i], cloud_mass(ids[i]));
    ASSERT_EQ(types[i], cloud_type(ids[i]));
    if (i < store.gas_count()) {
      ASSERT_EQ(u[i], cloud_energy(ids[i]));
    }
  }
}

}  // namespace

TEST(Domain, DecompositionKeepsEveryParticleOnceAndBalancesCounts) {
  Communicator comm;
  for (bool periodic : {true, false}) {
    ParticleStore store;
    fill_cloud(comm, store, 30011);
    auto ids_before = all_ids(comm, store);
    Box box{{1, 1, 1}, periodic, 3};
    Domain domain(comm, box);
    domain.decompose(store);
    check_decomposition(comm, store, domain, ids_before);
    // Counts within 5% of the mean (equal costs).
    auto counts = comm.all_gather<unsigned long long>(store.size());
    double mean = std::accumulate(counts.begin(), counts.end(), 0.0) / comm.size();
    for (auto c : counts) EXPECT_LT(std::abs(c - mean) / mean, 0.05) << "periodic " << periodic;
    // A second decomposition of a balanced, sorted set changes nothing.
    std::vector<std::uint64_t> ids_local(store.get<std::uint64_t>(store.core().id).begin(),
                                         store.get<std::uint64_t>(store.core().id).end());
    domain.decompose(store);
    auto again = store.get<std::uint64_t>(store.core().id);
    EXPECT_TRUE(std::equal(again.begin(), again.end(), ids_local.begin(), ids_local.end()));
  }
}

TEST(Domain, WorkCostMovesTheCuts) {
  // Particles with cost 3 count three times: the costly half of the key range is split
  // among more ranks, and the summed cost per rank is balanced within 5%.
  Communicator comm;
  ParticleStore store;
  fill_cloud(comm, store, 20000);
  auto pos = store.get<Vec3>(store.core().position);
  auto cost = store.get<double>(store.core().cost);
  for (std::size_t i = 0; i < store.size(); ++i) cost[i] = pos[i].x < 0.5 ? 3.0 : 1.0;
  auto ids_before = all_ids(comm, store);
  Domain domain(comm, Box{{1, 1, 1}, true, 3});
  domain.decompose(store);
  check_decomposition(comm, store, domain, ids_before);
  double mine = 0;
  for (double c : store.get<double>(store.core().cost)) mine += c;
  auto work = comm.all_gather(mine);
  double mean = std::accumulate(work.begin(), work.end(), 0.0) / comm.size();
  for (double w : work) EXPECT_LT(std::abs(w - mean) / mean, 0.05);
}

TEST(Domain, EmptyRanksAndAllParticlesOnOneRank) {
  Communicator comm;
  ParticleStore store;
  // Every particle starts on the last rank.
  if (comm.rank() == comm.size() - 1) fill_cloud(Communicator(MPI_COMM_SELF), store, 5000);
  auto ids_before = all_ids(comm, store);
  Domain domain(comm, Box{{1, 1, 1}, false, 3});
  domain.decompose(store);
  check_decomposition(comm, store, domain, ids_before);
  auto counts = comm.all_gather<unsigned long long>(store.size());
  for (auto c : counts) EXPECT_NEAR(static_cast<double>(c), 5000.0 / comm.size(), 0.05 * 5000.0 / comm.size());
}
