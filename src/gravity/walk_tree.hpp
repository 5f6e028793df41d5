// The tree a gravity walk runs on: nodes with multipole moments and particles, local and
// imported alike, and the per-target walk with its opening criteria.
//
// A node's moments come from its particles (leaves) or its children (inner nodes) through
// the two functions below only, so that a node has bit-identical moments whichever rank
// computes it (src/gravity/essential_tree.hpp relies on that).
#pragma once
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "interactions.hpp"
#include "virial/core/vec3.hpp"
#include "virial/domain/peano_hilbert.hpp"

namespace virial::gravity {

// What a node is, for the walk and for other ranks: mass, centre of mass and second
// moments, the bounding box and key range of its particles, and the range of their
// softening supports.
struct NodeMoments {
  double mass = 0;
  Vec3 com;
  double h_max = 0, h_min = 0;     // largest and smallest spline support inside
  Quadrupole quadrupole;
  // What the walk does not read: the node's geometry comes from these once.
  Vec3 lo, hi;                     // bounding box of the node's particles
  std::uint64_t key_lo = 0, key_hi = 0;  // smallest and largest Peano-Hilbert key inside
};

// A particle as the walk sees it.
struct WalkParticle {
  Vec3 position;
  double mass;
  double support;   // spline support h = 2.8 eps
  std::uint32_t self;  // local index of the particle, or kNotLocal: skips the self term
};
inline constexpr std::uint32_t kNotLocal = std::numeric_limits<std::uint32_t>::max();

// A node's geometry is GADGET's: the octree cell its particles share (the smallest cell
// of the key grid holding its key range), side l and centre; the criteria use l and the
// safety box is centred on the cell. A particle outside the mapped cube (clamped key)
// can stick out of its cell: then l grows to the cube about the centre that holds the
// bounding box.
struct WalkNode {
  // Inside: children [first_child, first_child + child_count) of the walk tree, or (a
  // leaf) particles [first_particle, first_particle + particle_count). Neither: an imported
  // node whose inside was not sent (its walks never open it).
  std::int32_t first_child = -1, child_count = 0;
  std::uint32_t first_particle = 0, particle_count = 0;
  Vec3 centre;        // of the node's cell
  double size = 0;    // l: the side of the cell
  double size2 = 0;   // l^2
  NodeMoments moments;
  bool unresolved() const { return child_count == 0 && particle_count == 0; }
};

// The moments of `particles` (with their keys), summed in that order.
NodeMoments moments_of_particles(std::span<const WalkParticle> particles, std::span<const std::uint64_t> keys);
// The moments of a node from its children's, in the children's order.
NodeMoments moments_of_children(std::span<const NodeMoments* const> children);
// A walk node with these moments, its cell on the key grid of `mapping`, no inside yet.
WalkNode make_walk_node(const NodeMoments& moments, const HilbertMapping& mapping);

// ---------------------------------------------------------------- opening criteria

// The safety box: a node is opened for targets within kSafetyBox l of its cell's centre
// in every coordinate, which opens every node that contains the target. GADGET-4
// (gwalk.cc: dist < len) uses 1 with either criterion; GADGET-2 (forcetree.c) used 0.6
// with the relative one only. With 1 the relative criterion's largest error on a
// Plummer sphere halves (7.4e-3 to 4.0e-3 at ErrTolForceAcc 0.005) for 2% more
// interactions; geometric walks with theta <= 0.5 do not notice.
inline constexpr double kSafetyBox = 1.0;

struct Criterion {
  bool relative = false;
  double theta2 = 0.25;  // ErrTolTheta^2 (geometric)
  bool quadrupole = true;
};

// What a target brings to the walk.
struct Target {
  Vec3 position;
  double support;        // its spline support h
  double accel_limit;    // relative criterion: ErrTolForceAcc |a_old| / G
  std::uint32_t self;    // its local index
};

// Whether `target` must open `node` (d = target - com, r2 = |d|^2):
//  - safety box: |x_k - centre_k| <= l for every k;
//  - geometric: l^2 > theta^2 r^2; relative (GADGET-2 eq. 18): M l^2 > (alpha |a_old| / G) r^4;
//  - softening (GADGET-4): the node holds larger supports than the target's, mixed, and
//    the target is inside the largest one.
inline bool must_open(const WalkNode& node, const Target& target, double r2, const Criterion& criterion) {
  const double reach = kSafetyBox * node.size;
  if (std::abs(target.position.x - node.centre.x) <= reach && std::abs(target.position.y - node.centre.y) <= reach &&
      std::abs(target.position.z - node.centre.z) <= reach)
    return true;
  if (criterion.relative) {
    if (node.moments.mass * node.size2 > target.accel_limit * r2 * r2) return true;
  } else if (node.size2 > criterion.theta2 * r2) {
    return true;
  }
  const NodeMoments& m = node.moments;
  return m.h_max > target.support && m.h_min < m.h_max && r2 < m.h_max * m.h_max;
}

// A box around some of a rank's targets, for the essential-tree export.
struct TargetRegion {
  Vec3 lo, hi;
  double accel_limit;  // the smallest of its targets' (relative criterion)
};

// Whether some target inside `region` may open `node`: must_open at the region's point
// nearest to the centre of mass (and nearest to the safety box), with the region's
// smallest acceleration limit. Every term is a monotonic function of the same terms in
// must_open, so "false" here implies "false" there for every target in the box; the
// small margin only guards against a compiler evaluating the two differently.
inline bool may_open(const WalkNode& node, const TargetRegion& region, const Criterion& criterion) {
  constexpr double margin = 1 + 1e-9;
  const double reach = kSafetyBox * node.size * margin;
  bool in_safety_box = true;
  double r2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double c = node.centre[k], s = node.moments.com[k];
    const double to_centre = c < region.lo[k] ? region.lo[k] - c : (c > region.hi[k] ? c - region.hi[k] : 0.0);
    if (to_centre > reach) in_safety_box = false;
    const double to_com = s < region.lo[k] ? region.lo[k] - s : (s > region.hi[k] ? s - region.hi[k] : 0.0);
    r2 += to_com * to_com;
  }
  if (in_safety_box) return true;
  r2 /= margin;
  if (criterion.relative) {
    if (node.moments.mass * node.size2 > region.accel_limit * r2 * r2) return true;
  } else if (node.size2 > criterion.theta2 * r2) {
    return true;
  }
  const NodeMoments& m = node.moments;
  return m.h_min < m.h_max && r2 < m.h_max * m.h_max;
}

// ---------------------------------------------------------------- the walk

struct WalkTree {
  std::vector<WalkNode> nodes;
  std::vector<WalkParticle> particles;
  std::int32_t root = -1;
};

struct WalkCounts {
  std::uint64_t nodes = 0, particles = 0, unresolved = 0;
};

// The acceleration and potential per unit G of one target: depth first from the root,
// children in key order, so the order of the sum depends on the tree alone.
inline Pull walk(const WalkTree& tree, const Target& target, const Criterion& criterion, WalkCounts& counts,
                 std::vector<std::int32_t>& stack) {
  if (tree.root < 0) return {};
  // Sums in locals (kept in registers), added to in the order of the walk.
  Vec3 acc;
  double pot = 0;
  std::uint64_t nodes = 0, particles = 0, unresolved = 0;
  const auto add = [&](const Pull& term) {
    acc += term.acc;
    pot += term.pot;
  };
  stack.clear();
  stack.push_back(tree.root);
  while (!stack.empty()) {
    const WalkNode& node = tree.nodes[stack.back()];
    stack.pop_back();
    const Vec3 d = target.position - node.moments.com;
    const double r2 = norm2(d);
    if (must_open(node, target, r2, criterion) && !node.unresolved()) {
      if (node.child_count > 0) {
        for (std::int32_t c = node.child_count - 1; c >= 0; --c) stack.push_back(node.first_child + c);
      } else {
        for (std::uint32_t k = node.first_particle; k < node.first_particle + node.particle_count; ++k) {
          const WalkParticle& p = tree.particles[k];
          if (p.self == target.self) continue;
          const Vec3 dp = target.position - p.position;
          const double h = p.support > target.support ? p.support : target.support;
          add(point_mass(dp, norm2(dp), p.mass, h));
          ++particles;
        }
      }
      continue;
    }
    if (node.unresolved() && must_open(node, target, r2, criterion)) ++unresolved;
    const double h = node.moments.h_max > target.support ? node.moments.h_max : target.support;
    add(criterion.quadrupole ? quadrupole_node(d, r2, node.moments.mass, node.moments.quadrupole, h)
                             : point_mass(d, r2, node.moments.mass, h));
    ++nodes;
  }
  counts.nodes += nodes;
  counts.particles += particles;
  counts.unresolved += unresolved;
  return {acc, pot};
}

}  // namespace virial::gravity
