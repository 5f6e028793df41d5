#include "walk_tree.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

namespace virial::gravity {

namespace {
void add_outer_product(Quadrupole& q, const Vec3& y, double m) {
  q.xx += m * y.x * y.x;
  q.yy += m * y.y * y.y;
  q.zz += m * y.z * y.z;
  q.xy += m * y.x * y.y;
  q.xz += m * y.x * y.z;
  q.yz += m * y.y * y.z;
}
void add(Quadrupole& q, const Quadrupole& other) {
  q.xx += other.xx;
  q.yy += other.yy;
  q.zz += other.zz;
  q.xy += other.xy;
  q.xz += other.xz;
  q.yz += other.yz;
}
}  // namespace

// Both functions are out of line on purpose: every rank must compute a node's moments
// with the same instructions (an inlined copy may be contracted differently).
[[gnu::noinline]] NodeMoments moments_of_particles(std::span<const WalkParticle> particles,
                                                   std::span<const std::uint64_t> keys) {
  NodeMoments m;
  if (particles.empty()) return m;
  m.lo = m.hi = particles.front().position;
  m.h_max = m.h_min = particles.front().support;
  m.key_lo = *std::min_element(keys.begin(), keys.end());
  m.key_hi = *std::max_element(keys.begin(), keys.end());
  Vec3 weighted;
  for (const WalkParticle& p : particles) {
    m.mass += p.mass;
    weighted += p.position * p.mass;
    for (int k = 0; k < 3; ++k) {
      m.lo[k] = std::min(m.lo[k], p.position[k]);
      m.hi[k] = std::max(m.hi[k], p.position[k]);
    }
    m.h_max = std::max(m.h_max, p.support);
    m.h_min = std::min(m.h_min, p.support);
  }
  // Massless particles (allowed in the ICs) leave the centre of the box as the centre.
  m.com = m.mass > 0 ? weighted * (1 / m.mass) : (m.lo + m.hi) * 0.5;
  for (const WalkParticle& p : particles) add_outer_product(m.quadrupole, p.position - m.com, p.mass);
  return m;
}

[[gnu::noinline]] NodeMoments moments_of_children(std::span<const NodeMoments* const> children) {
  NodeMoments m;
  if (children.empty()) return m;
  m.lo = children.front()->lo;
  m.hi = children.front()->hi;
  m.h_max = children.front()->h_max;
  m.h_min = children.front()->h_min;
  m.key_lo = children.front()->key_lo;
  m.key_hi = children.front()->key_hi;
  Vec3 weighted;
  for (const NodeMoments* c : children) {
    m.key_lo = std::min(m.key_lo, c->key_lo);
    m.key_hi = std::max(m.key_hi, c->key_hi);
    m.mass += c->mass;
    weighted += c->com * c->mass;
    for (int k = 0; k < 3; ++k) {
      m.lo[k] = std::min(m.lo[k], c->lo[k]);
      m.hi[k] = std::max(m.hi[k], c->hi[k]);
    }
    m.h_max = std::max(m.h_max, c->h_max);
    m.h_min = std::min(m.h_min, c->h_min);
  }
  m.com = m.mass > 0 ? weighted * (1 / m.mass) : (m.lo + m.hi) * 0.5;
  // Parallel axes: Q = sum_c [Q_c + M_c (s_c - s)(s_c - s)].
  for (const NodeMoments* c : children) {
    add(m.quadrupole, c->quadrupole);
    add_outer_product(m.quadrupole, c->com - m.com, c->mass);
  }
  return m;
}

[[gnu::noinline]] WalkNode make_walk_node(const NodeMoments& moments, const HilbertMapping& mapping) {
  WalkNode node;
  node.moments = moments;
  // The cell: the key digits (3 bits per level, 21 levels) key_lo and key_hi share.
  const std::uint64_t differ = moments.key_lo ^ moments.key_hi;
  const int level = differ == 0 ? kHilbertBits : kHilbertBits - 1 - (63 - std::countl_zero(differ)) / 3;
  const std::array<std::uint32_t, 3> finest = hilbert_cell(moments.key_lo);
  const double side = std::ldexp(mapping.side, -level);
  for (int k = 0; k < 3; ++k)
    node.centre[k] = mapping.origin[k] + (static_cast<double>(finest[k] >> (kHilbertBits - level)) + 0.5) * side;
  double half = 0.5 * side;
  for (int k = 0; k < 3; ++k)
    half = std::max({half, node.centre[k] - moments.lo[k], moments.hi[k] - node.centre[k]});
  node.size = 2 * half;
  node.size2 = node.size * node.size;
  return node;
}

}  // namespace virial::gravity
