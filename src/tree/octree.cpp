#include "virial/tree/octree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace virial {

void Octree::build(std::span<const Vec3> positions, const HilbertMapping& mapping, const Box& box, int leaf_size) {
  box_ = box;
  leaf_size_ = std::max(1, leaf_size);
  const std::size_t n = positions.size();
  std::vector<std::uint64_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = mapping.key(positions[i]);
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  std::vector<std::uint64_t> sorted_keys(n);
  sorted_positions_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    sorted_keys[k] = keys[order_[k]];
    sorted_positions_[k] = positions[order_[k]];
  }
  nodes_.clear();
  if (n == 0) return;
  nodes_.reserve(2 * n / leaf_size_ + 16);
  TreeNode root;
  root.first = 0;
  root.count = static_cast<std::uint32_t>(n);
  nodes_.push_back(root);
  build_node(0, sorted_keys, 0);
}

void Octree::build_node(int index, const std::vector<std::uint64_t>& keys, int level) {
  TreeNode node = nodes_[index];
  constexpr double inf = std::numeric_limits<double>::infinity();
  node.lo = {inf, inf, inf};
  node.hi = {-inf, -inf, -inf};
  for (std::uint32_t k = node.first; k < node.first + node.count; ++k)
    for (int d = 0; d < 3; ++d) {
      node.lo[d] = std::min(node.lo[d], sorted_positions_[k][d]);
      node.hi[d] = std::max(node.hi[d], sorted_positions_[k][d]);
    }
  if (static_cast<int>(node.count) <= leaf_size_ || level >= kHilbertBits) {
    nodes_[index] = node;
    return;
  }
  // Children: runs of equal 3-bit key digit at this level; contiguous in key order.
  const int shift = 3 * (kHilbertBits - 1 - level);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;  // (first, count)
  std::uint32_t start = node.first;
  const std::uint32_t end = node.first + node.count;
  while (start < end) {
    const std::uint64_t digit = (keys[start] >> shift) & 7u;
    std::uint32_t stop = start + 1;
    while (stop < end && ((keys[stop] >> shift) & 7u) == digit) ++stop;
    runs.emplace_back(start, stop - start);
    start = stop;
  }
  if (runs.size() == 1) {  // all in one octant: descend without making a node
    nodes_[index] = node;
    build_node(index, keys, level + 1);
    return;
  }
  node.first_child = static_cast<std::int32_t>(nodes_.size());
  node.child_count = static_cast<std::int32_t>(runs.size());
  nodes_[index] = node;
  for (const auto& [first, count] : runs) {
    TreeNode child;
    child.first = first;
    child.count = count;
    nodes_.push_back(child);
  }
  for (int c = 0; c < node.child_count; ++c) build_node(node.first_child + c, keys, level + 1);
}

void Octree::set_max_support(std::span<const double> support) {
  // Children come after their parent, so one reverse pass fills every node.
  for (std::size_t n = nodes_.size(); n-- > 0;) {
    TreeNode& node = nodes_[n];
    double m = 0;
    if (node.is_leaf()) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) m = std::max(m, support[order_[k]]);
    } else {
      for (int c = 0; c < node.child_count; ++c) m = std::max(m, nodes_[node.first_child + c].max_support);
    }
    node.max_support = m;
  }
}

}  // namespace virial
