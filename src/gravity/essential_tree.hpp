// The gravity tree across ranks: one octree of all particles by Peano-Hilbert key, the
// same on any number of ranks, of which each rank holds what its walks need.
//
// - Local tree: the Octree (tree/octree.hpp) over the rank's particles, with moments.
// - Top: the cells that hold particles of two or more ranks, found level by level with
//   one small allreduce per level and replicated on every rank. Its leaves are cells
//   that belong to one rank (the owner's local tree has a node with exactly their
//   particles, so the same subtree and moments), or shared cells small enough to be a
//   tree leaf (their few particles are sent to every rank). Top moments are combined
//   from their children's as a local tree combines its own, so they are bit-identical
//   to the one-rank tree's.
// - Locally essential tree (Salmon 1991; Dubinski 1996): every rank describes the boxes
//   around its active particles (coarse nodes of its local tree) with the smallest
//   acceleration limit inside; each owner walks its subtrees against each other rank's
//   boxes and sends every node those walks reach, opening a node further only where a
//   point of some box would open it (the criterion at the box's nearest point, which
//   bounds it for every target inside), and particles only at leaves that must be opened.
//   The receiver links these subtrees under the top leaves they belong to.
// A target then meets exactly the nodes, in exactly the order, of a walk of the one-rank
// tree, so forces agree across rank counts to the last bit.
//
// This holds for any distribution of particles over ranks; one that is not contiguous in
// key (particles drifted out of their rank's key range since the last decomposition)
// only makes the top larger.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "virial/core/communicator.hpp"
#include "virial/domain/peano_hilbert.hpp"
#include "virial/tree/octree.hpp"
#include "walk_tree.hpp"

namespace virial::gravity {

struct ExchangeCounts {
  std::uint64_t top_nodes = 0;
  std::uint64_t imported_nodes = 0, imported_particles = 0;
  std::uint64_t exported_nodes = 0, exported_particles = 0;
};

class EssentialTree {
 public:
  // Builds the local tree, the replicated top and its shared leaves over the local
  // particles (positions in internal length, masses, spline supports, IDs). Collective.
  void build(const Communicator& comm, std::span<const Vec3> positions, std::span<const double> masses,
             std::span<const double> supports, std::span<const std::uint64_t> ids, const HilbertMapping& mapping,
             int leaf_size);

  // Boxes around the targets (target_of_local[i]: index into `targets` of local particle
  // i, or -1): the local tree's largest nodes of at most kParticlesPerRegion particles
  // (at most about kMaxRegionsPerRank boxes), each the bounding box of its targets.
  std::vector<TargetRegion> regions(std::span<const Target> targets, std::span<const std::int32_t> target_of_local) const;

  // Replaces the imported part of the tree by the essential trees the other ranks send
  // for `my_regions` under `criterion`. Collective.
  void import(const Communicator& comm, const std::vector<TargetRegion>& my_regions, const Criterion& criterion);

  const WalkTree& tree() const { return tree_; }
  const ExchangeCounts& counts() const { return counts_; }

  // Smaller boxes open fewer remote nodes, but every rank tests every box: on a Plummer
  // sphere of 10^5 particles on 2 ranks, boxes of 32 particles import 12% fewer particles
  // than 64 boxes per rank with the relative criterion (the same with the geometric one).
  static constexpr std::uint32_t kParticlesPerRegion = 32;
  static constexpr std::size_t kMaxRegionsPerRank = 1024;

 private:
  enum class Kind : std::uint8_t { Inner, OwnedLeaf, SharedLeaf };
  struct TopNode {
    int level = 0;            // cell: keys with this prefix of 3 * level bits
    std::uint64_t prefix = 0;
    std::uint64_t count = 0;  // particles on all ranks
    Kind kind = Kind::Inner;
    int owner = -1;           // OwnedLeaf
    std::int32_t first_child = -1, child_count = 0;  // into top_
  };

  std::uint64_t local_count(int level, std::uint64_t prefix, std::uint32_t* first) const;
  void build_top(const Communicator& comm, int leaf_size);
  void link_own_leaf(std::size_t t);
  void gather_foreign_leaves(const Communicator& comm);
  void gather_shared_leaves(const Communicator& comm, std::span<const std::uint64_t> ids);
  void export_top(std::size_t t, const std::vector<std::int32_t>& boxes, std::span<const TargetRegion> regions,
                  const Criterion& criterion, int me, std::vector<std::byte>& out);
  void export_subtree(std::size_t t, const std::vector<std::int32_t>& boxes, std::span<const TargetRegion> regions,
                      const Criterion& criterion, std::vector<std::byte>& out);
  std::int32_t top_walk_index(std::size_t t) const { return static_cast<std::int32_t>(local_nodes_ + t); }

  HilbertMapping mapping_;
  Octree local_;
  std::vector<std::uint64_t> keys_;  // local keys in tree order
  std::vector<TopNode> top_;
  std::size_t local_nodes_ = 0;
  std::size_t base_nodes_ = 0, base_particles_ = 0;  // the tree before imports
  std::vector<std::size_t> foreign_leaves_;           // top leaves owned by other ranks
  WalkTree tree_;
  ExchangeCounts counts_;
};

}  // namespace virial::gravity
