// Ghosts: copies of remote gas particles that local kernels can reach. Each rank
// describes the space its gas needs as a few boxes (coarse tree nodes) with a reach
// (the largest kernel support inside, with a margin); every rank sends the others the
// records of its particles that lie within reach of one of their boxes, or whose own
// support reaches one. Periodic boundaries need no image copies: separations are taken
// as nearest images everywhere.
#pragma once
#include <cstddef>
#include <cstring>
#include <functional>
#include <span>
#include <vector>

#include "virial/core/communicator.hpp"
#include "virial/tree/octree.hpp"

namespace virial {

struct GhostRegion {
  Vec3 lo, hi;   // bounding box of the particles it covers
  double reach;  // how far beyond the box kernels of those particles may reach
};

// Coarse nodes of `tree` that together hold every particle, each with the largest
// `reach` of its particles; `particle_region[i]` gets the region of particle i.
std::vector<GhostRegion> covering_regions(const Octree& tree, std::span<const double> reach,
                                          std::vector<int>& particle_region, std::size_t regions_wanted = 64);

// Which local particles each rank needs as ghosts: for rank r (r != this rank), the
// indices j with distance(x_j, box) < max(reach, support[j]) for some box of r.
// `local_tree` is over the local gas with set_max_support(support) done. Collective.
std::vector<std::vector<std::uint32_t>> ghost_destinations(const Communicator& comm, const Octree& local_tree,
                                                           std::span<const double> support,
                                                           const std::vector<GhostRegion>& my_regions);

// Sends the records of `destinations` (pack(i, out) writes record_bytes for particle i)
// and returns what arrived, in source-rank order. Collective.
std::vector<std::byte> send_ghost_records(const Communicator& comm,
                                          const std::vector<std::vector<std::uint32_t>>& destinations,
                                          std::size_t record_bytes,
                                          const std::function<void(std::uint32_t, std::byte*)>& pack,
                                          std::vector<int>* source_rank = nullptr);

}  // namespace virial
