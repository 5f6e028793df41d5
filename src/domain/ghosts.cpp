#include "virial/domain/ghosts.hpp"

#include <algorithm>

namespace virial {

std::vector<GhostRegion> covering_regions(const Octree& tree, std::span<const double> reach,
                                          std::vector<int>& particle_region, std::size_t regions_wanted) {
  std::vector<GhostRegion> regions;
  particle_region.assign(tree.size(), -1);
  if (tree.nodes().empty()) return regions;
  const std::uint32_t target = std::max<std::uint32_t>(
      16, static_cast<std::uint32_t>(tree.size() / std::max<std::size_t>(1, regions_wanted)));
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const TreeNode& node = tree.nodes()[stack.back()];
    stack.pop_back();
    if (node.count > target && !node.is_leaf()) {
      for (int c = 0; c < node.child_count; ++c) stack.push_back(node.first_child + c);
      continue;
    }
    GhostRegion region{node.lo, node.hi, 0.0};
    const int index = static_cast<int>(regions.size());
    for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
      const std::uint32_t i = tree.order()[k];
      region.reach = std::max(region.reach, reach[i]);
      particle_region[i] = index;
    }
    regions.push_back(region);
  }
  return regions;
}

std::vector<std::vector<std::uint32_t>> ghost_destinations(const Communicator& comm, const Octree& local_tree,
                                                           std::span<const double> support,
                                                           const std::vector<GhostRegion>& my_regions) {
  // Every rank learns every rank's regions (7 doubles each).
  std::vector<double> mine;
  for (const auto& r : my_regions) mine.insert(mine.end(), {r.lo.x, r.lo.y, r.lo.z, r.hi.x, r.hi.y, r.hi.z, r.reach});
  std::vector<int> counts = comm.all_gather(static_cast<int>(mine.size()));
  std::vector<int> displs(comm.size(), 0);
  for (int r = 1; r < comm.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<double> all(displs.back() + counts.back());
  MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                 MPI_DOUBLE, comm.raw());

  std::vector<std::vector<std::uint32_t>> destinations(comm.size());
  std::vector<char> taken(local_tree.size());
  const auto& nodes = local_tree.nodes();
  for (int r = 0; r < comm.size(); ++r) {
    if (r == comm.rank() || nodes.empty()) continue;
    std::fill(taken.begin(), taken.end(), 0);
    for (int k = displs[r]; k < displs[r] + counts[r]; k += 7) {
      const Vec3 lo{all[k], all[k + 1], all[k + 2]}, hi{all[k + 3], all[k + 4], all[k + 5]};
      const double reach = all[k + 6];
      std::vector<int> stack = {0};
      while (!stack.empty()) {
        const TreeNode& node = nodes[stack.back()];
        stack.pop_back();
        const double limit = std::max(reach, node.max_support);
        if (local_tree.distance2_between(node.lo, node.hi, lo, hi) >= limit * limit) continue;
        if (!node.is_leaf()) {
          for (int c = 0; c < node.child_count; ++c) stack.push_back(node.first_child + c);
          continue;
        }
        for (std::uint32_t q = node.first; q < node.first + node.count; ++q) {
          const std::uint32_t j = local_tree.order()[q];
          if (taken[j]) continue;
          // A point is a box of size zero.
          const double lim = std::max(reach, support[j]);
          Vec3 p = local_tree.node_position(q);
          if (local_tree.distance2_between(p, p, lo, hi) < lim * lim) {
            taken[j] = 1;
            destinations[r].push_back(j);
          }
        }
      }
    }
    std::sort(destinations[r].begin(), destinations[r].end());
  }
  return destinations;
}

std::vector<std::byte> send_ghost_records(const Communicator& comm,
                                          const std::vector<std::vector<std::uint32_t>>& destinations,
                                          std::size_t record_bytes,
                                          const std::function<void(std::uint32_t, std::byte*)>& pack,
                                          std::vector<int>* source_rank) {
  std::vector<std::size_t> counts(comm.size());
  std::size_t total = 0;
  for (int r = 0; r < comm.size(); ++r) total += (counts[r] = destinations[r].size() * record_bytes);
  std::vector<std::byte> send(total);
  std::byte* out = send.data();
  for (int r = 0; r < comm.size(); ++r)
    for (std::uint32_t i : destinations[r]) {
      pack(i, out);
      out += record_bytes;
    }
  std::vector<std::size_t> received_counts;
  std::vector<std::byte> received = comm.all_to_all_bytes(send, counts, received_counts);
  if (source_rank) {
    source_rank->clear();
    for (int r = 0; r < comm.size(); ++r) source_rank->insert(source_rank->end(), received_counts[r] / record_bytes, r);
  }
  return received;
}

}  // namespace virial
