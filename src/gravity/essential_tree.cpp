#include "essential_tree.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

namespace virial::gravity {

namespace {

// Every rank's bytes, concatenated in rank order; offsets[r] is where rank r's begin
// (offsets has size() + 1 entries). The tree import is one of the few places that talks
// to MPI directly (DESIGN.md "MPI").
std::vector<std::byte> all_gather_bytes(const Communicator& comm, std::span<const std::byte> mine,
                                        std::vector<std::size_t>& offsets) {
  std::vector<int> counts = comm.all_gather(static_cast<int>(mine.size()));
  std::vector<int> displs(comm.size(), 0);
  offsets.assign(comm.size() + 1, 0);
  for (int r = 0; r < comm.size(); ++r) {
    if (r > 0) displs[r] = displs[r - 1] + counts[r - 1];
    offsets[r + 1] = offsets[r] + static_cast<std::size_t>(counts[r]);
  }
  std::vector<std::byte> all(offsets.back());
  MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, all.data(), counts.data(), displs.data(),
                 MPI_BYTE, comm.raw());
  return all;
}

template <class T>
void append(std::vector<std::byte>& out, const T& value) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &value, sizeof(T));
}
template <class T>
T read(const std::vector<std::byte>& in, std::size_t& at) {
  T value;
  std::memcpy(&value, in.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

// A top leaf's moments, from its owner.
struct LeafRecord {
  std::int32_t top;
  NodeMoments moments;
};
// A particle of a shared leaf, sent to every rank.
struct SharedRecord {
  std::int32_t top;
  std::uint32_t local;  // index on its rank
  std::uint64_t key, id;
  Vec3 position;
  double mass, support;
};
// The essential tree of one top leaf: a header, then nodes and particles.
struct SubtreeHeader {
  std::int32_t top;
  std::uint32_t nodes, particles;
};
struct ExportNode {
  NodeMoments moments;
  std::int32_t first_child, child_count;     // within the subtree
  std::uint32_t first_particle, particle_count;
};
struct ExportParticle {
  Vec3 position;
  double mass, support;
};

// The boxes of `boxes` for which some target may open `node`.
void filter_boxes(const WalkNode& node, std::span<const std::int32_t> boxes, std::span<const TargetRegion> regions,
                  const Criterion& criterion, std::vector<std::int32_t>& out) {
  for (std::int32_t b : boxes)
    if (may_open(node, regions[b], criterion)) out.push_back(b);
}

}  // namespace

// ---------------------------------------------------------------- local tree and top

std::uint64_t EssentialTree::local_count(int level, std::uint64_t prefix, std::uint32_t* first) const {
  const int shift = 3 * (kHilbertBits - level);
  const std::uint64_t lo = prefix << shift, hi = (prefix + 1) << shift;
  const auto begin = std::lower_bound(keys_.begin(), keys_.end(), lo);
  const auto end = std::lower_bound(begin, keys_.end(), hi);
  if (first) *first = static_cast<std::uint32_t>(begin - keys_.begin());
  return static_cast<std::uint64_t>(end - begin);
}

void EssentialTree::build(const Communicator& comm, std::span<const Vec3> positions, std::span<const double> masses,
                          std::span<const double> supports, std::span<const std::uint64_t> ids,
                          const HilbertMapping& mapping, int leaf_size) {
  mapping_ = mapping;
  // Gravity ignores periodicity for now (no Ewald or PM): the tree takes open boundaries.
  local_.build(positions, mapping, Box{}, leaf_size);
  const std::size_t n = positions.size();
  const auto& order = local_.order();
  const auto& octree = local_.nodes();
  keys_.resize(n);
  tree_.nodes.clear();
  tree_.particles.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::uint32_t i = order[q];
    keys_[q] = mapping.key(local_.node_position(static_cast<std::uint32_t>(q)));
    tree_.particles[q] = {positions[i], masses[i], supports[i], i};
  }
  // Local nodes mirror the octree's (walk index = octree index); children follow their
  // parent, so one reverse pass computes every node's moments from below.
  local_nodes_ = octree.size();
  std::vector<NodeMoments> moments(local_nodes_);
  std::vector<const NodeMoments*> children;
  for (std::size_t k = local_nodes_; k-- > 0;) {
    const TreeNode& node = octree[k];
    if (node.is_leaf()) {
      moments[k] = moments_of_particles(std::span(tree_.particles).subspan(node.first, node.count),
                                        std::span(keys_).subspan(node.first, node.count));
    } else {
      children.clear();
      for (int c = 0; c < node.child_count; ++c) children.push_back(&moments[node.first_child + c]);
      moments[k] = moments_of_children(children);
    }
  }
  tree_.nodes.reserve(local_nodes_ + 64);
  for (std::size_t k = 0; k < local_nodes_; ++k) {
    WalkNode w = make_walk_node(moments[k], mapping_);
    const TreeNode& node = octree[k];
    if (node.is_leaf()) {
      w.first_particle = node.first;
      w.particle_count = node.count;
    } else {
      w.first_child = node.first_child;
      w.child_count = node.child_count;
    }
    tree_.nodes.push_back(w);
  }

  build_top(comm, leaf_size);
  tree_.nodes.resize(local_nodes_ + top_.size());
  for (std::size_t t = 0; t < top_.size(); ++t)
    if (top_[t].kind == Kind::OwnedLeaf && top_[t].owner == comm.rank()) link_own_leaf(t);
  gather_foreign_leaves(comm);
  gather_shared_leaves(comm, ids);
  // Inner top nodes from their children, bottom up (children follow their parent).
  for (std::size_t t = top_.size(); t-- > 0;) {
    if (top_[t].kind != Kind::Inner) continue;
    children.clear();
    for (int c = 0; c < top_[t].child_count; ++c)
      children.push_back(&tree_.nodes[top_walk_index(top_[t].first_child + c)].moments);
    WalkNode w = make_walk_node(moments_of_children(children), mapping_);
    w.first_child = top_walk_index(top_[t].first_child);
    w.child_count = top_[t].child_count;
    tree_.nodes[top_walk_index(t)] = w;
  }
  tree_.root = top_.empty() ? -1 : top_walk_index(0);
  base_nodes_ = tree_.nodes.size();
  base_particles_ = tree_.particles.size();
  foreign_leaves_.clear();
  for (std::size_t t = 0; t < top_.size(); ++t)
    if (top_[t].kind == Kind::OwnedLeaf && top_[t].owner != comm.rank()) foreign_leaves_.push_back(t);
  counts_ = {};
  counts_.top_nodes = top_.size();
}

// The cells of the global octree that hold particles of two or more ranks. A cell is
// refined as Octree::build refines one (more than leaf_size particles, below the finest
// key level); a cell with a single non-empty child stays one node (the child), as
// Octree::build does not make nodes for such cells either.
void EssentialTree::build_top(const Communicator& comm, int leaf_size) {
  top_.clear();
  const auto classify = [&](TopNode& node, long long ranks_with, int owner) {
    if (ranks_with == 1) {
      node.kind = Kind::OwnedLeaf;
      node.owner = owner;
    } else if (node.count <= static_cast<std::uint64_t>(leaf_size) || node.level >= kHilbertBits) {
      node.kind = Kind::SharedLeaf;
    } else {
      node.kind = Kind::Inner;
    }
  };
  const std::uint64_t n = keys_.size();
  unsigned long long root_counts[2] = {n, n > 0 ? 1ull : 0ull};
  comm.sum_in_place(std::span<unsigned long long>(root_counts, 2));
  const int root_owner = comm.max(n > 0 ? comm.rank() : -1);
  if (root_counts[0] == 0) return;
  TopNode root;
  root.count = root_counts[0];
  classify(root, static_cast<long long>(root_counts[1]), root_owner);
  top_.push_back(root);
  std::vector<std::size_t> open;
  if (root.kind == Kind::Inner) open.push_back(0);
  std::vector<unsigned long long> counts;
  std::vector<int> owners;
  while (!open.empty()) {
    counts.assign(16 * open.size(), 0);
    owners.assign(8 * open.size(), -1);
    for (std::size_t i = 0; i < open.size(); ++i)
      for (int digit = 0; digit < 8; ++digit) {
        const TopNode& node = top_[open[i]];
        const std::uint64_t c = local_count(node.level + 1, (node.prefix << 3) | digit, nullptr);
        counts[2 * (8 * i + digit)] = c;
        counts[2 * (8 * i + digit) + 1] = c > 0 ? 1 : 0;
        if (c > 0) owners[8 * i + digit] = comm.rank();
      }
    comm.sum_in_place(std::span<unsigned long long>(counts));
    comm.max_in_place(std::span<int>(owners));
    std::vector<std::size_t> next;
    for (std::size_t i = 0; i < open.size(); ++i) {
      int nonempty = 0, only = -1;
      for (int digit = 0; digit < 8; ++digit)
        if (counts[2 * (8 * i + digit)] > 0) ++nonempty, only = digit;
      const std::size_t t = open[i];
      if (nonempty == 1) {  // the same particles one level down: the same node
        top_[t].level += 1;
        top_[t].prefix = (top_[t].prefix << 3) | static_cast<std::uint64_t>(only);
        if (top_[t].level >= kHilbertBits) top_[t].kind = Kind::SharedLeaf;
        else next.push_back(t);
        continue;
      }
      top_[t].first_child = static_cast<std::int32_t>(top_.size());
      top_[t].child_count = nonempty;
      const TopNode parent = top_[t];
      for (int digit = 0; digit < 8; ++digit) {
        const std::size_t slot = 8 * i + digit;
        if (counts[2 * slot] == 0) continue;
        TopNode child;
        child.level = parent.level + 1;
        child.prefix = (parent.prefix << 3) | static_cast<std::uint64_t>(digit);
        child.count = counts[2 * slot];
        classify(child, static_cast<long long>(counts[2 * slot + 1]), owners[slot]);
        if (child.kind == Kind::Inner) next.push_back(top_.size());
        top_.push_back(child);
      }
    }
    open.swap(next);
  }
}

// A top leaf of this rank: the local node with exactly its particles (or, inside a local
// leaf, the particle range itself) supplies moments and inside.
void EssentialTree::link_own_leaf(std::size_t t) {
  std::uint32_t first = 0;
  const std::uint64_t count = local_count(top_[t].level, top_[t].prefix, &first);
  const auto& octree = local_.nodes();
  std::size_t k = 0;
  while (true) {
    const TreeNode& node = octree[k];
    if (node.first == first && node.count == count) {
      tree_.nodes[top_walk_index(t)] = tree_.nodes[k];
      return;
    }
    if (node.is_leaf()) break;
    std::size_t next = k;
    for (int c = 0; c < node.child_count; ++c) {
      const TreeNode& child = octree[node.first_child + c];
      if (first >= child.first && first < child.first + child.count) next = node.first_child + c;
    }
    if (next == k) throw std::logic_error("gravity: a top leaf matches no local tree node");
    k = next;
  }
  WalkNode w = make_walk_node(moments_of_particles(std::span(tree_.particles).subspan(first, count),
                                                   std::span(keys_).subspan(first, count)),
                              mapping_);
  w.first_particle = first;
  w.particle_count = static_cast<std::uint32_t>(count);
  tree_.nodes[top_walk_index(t)] = w;
}

void EssentialTree::gather_foreign_leaves(const Communicator& comm) {
  std::vector<std::byte> mine;
  for (std::size_t t = 0; t < top_.size(); ++t)
    if (top_[t].kind == Kind::OwnedLeaf && top_[t].owner == comm.rank())
      append(mine, LeafRecord{static_cast<std::int32_t>(t), tree_.nodes[top_walk_index(t)].moments});
  std::vector<std::size_t> offsets;
  const std::vector<std::byte> all = all_gather_bytes(comm, mine, offsets);
  for (int r = 0; r < comm.size(); ++r) {
    if (r == comm.rank()) continue;
    for (std::size_t at = offsets[r]; at < offsets[r + 1];) {
      const LeafRecord record = read<LeafRecord>(all, at);
      tree_.nodes[top_walk_index(record.top)] = make_walk_node(record.moments, mapping_);
    }
  }
}

// Shared leaves: cells with particles of several ranks and at most a leaf's worth of
// them (or all at one key). Every rank gets their particles, in key order as the
// one-rank tree holds them (ID breaks ties of equal keys).
void EssentialTree::gather_shared_leaves(const Communicator& comm, std::span<const std::uint64_t> ids) {
  std::vector<std::byte> mine;
  bool any_shared = false;
  for (std::size_t t = 0; t < top_.size(); ++t) {
    if (top_[t].kind != Kind::SharedLeaf) continue;
    any_shared = true;
    std::uint32_t first = 0;
    const std::uint64_t count = local_count(top_[t].level, top_[t].prefix, &first);
    for (std::uint32_t q = first; q < first + count; ++q) {
      const WalkParticle& p = tree_.particles[q];
      append(mine, SharedRecord{static_cast<std::int32_t>(t), p.self, keys_[q], ids[p.self], p.position, p.mass,
                                p.support});
    }
  }
  if (!any_shared) return;  // the top is the same on every rank, so all return together
  std::vector<std::size_t> offsets;
  const std::vector<std::byte> all = all_gather_bytes(comm, mine, offsets);
  std::vector<SharedRecord> records;
  for (int r = 0; r < comm.size(); ++r)
    for (std::size_t at = offsets[r]; at < offsets[r + 1];) {
      SharedRecord record = read<SharedRecord>(all, at);
      if (r != comm.rank()) record.local = kNotLocal;
      records.push_back(record);
    }
  std::sort(records.begin(), records.end(), [](const SharedRecord& a, const SharedRecord& b) {
    if (a.top != b.top) return a.top < b.top;
    return a.key != b.key ? a.key < b.key : a.id < b.id;
  });
  for (std::size_t begin = 0; begin < records.size();) {
    std::size_t end = begin;
    while (end < records.size() && records[end].top == records[begin].top) ++end;
    const std::uint32_t first = static_cast<std::uint32_t>(tree_.particles.size());
    std::vector<std::uint64_t> keys;
    for (std::size_t k = begin; k < end; ++k) {
      tree_.particles.push_back({records[k].position, records[k].mass, records[k].support, records[k].local});
      keys.push_back(records[k].key);
    }
    WalkNode w = make_walk_node(moments_of_particles(std::span(tree_.particles).subspan(first, end - begin), keys),
                                mapping_);
    w.first_particle = first;
    w.particle_count = static_cast<std::uint32_t>(end - begin);
    tree_.nodes[top_walk_index(records[begin].top)] = w;
    begin = end;
  }
}

// ---------------------------------------------------------------- target regions

std::vector<TargetRegion> EssentialTree::regions(std::span<const Target> targets,
                                                 std::span<const std::int32_t> target_of_local) const {
  std::vector<TargetRegion> out;
  const auto& octree = local_.nodes();
  if (octree.empty() || targets.empty()) return out;
  const std::uint32_t limit = std::max<std::uint32_t>(
      kParticlesPerRegion, static_cast<std::uint32_t>(local_.size() / kMaxRegionsPerRank));
  std::vector<std::size_t> stack = {0};
  while (!stack.empty()) {
    const TreeNode& node = octree[stack.back()];
    stack.pop_back();
    if (node.count > limit && !node.is_leaf()) {
      for (int c = 0; c < node.child_count; ++c) stack.push_back(node.first_child + c);
      continue;
    }
    bool any = false;
    TargetRegion region{};
    for (std::uint32_t q = node.first; q < node.first + node.count; ++q) {
      const std::int32_t t = target_of_local[local_.order()[q]];
      if (t < 0) continue;
      const Target& target = targets[t];
      if (!any) {
        region = {target.position, target.position, target.accel_limit};
        any = true;
      }
      for (int k = 0; k < 3; ++k) {
        region.lo[k] = std::min(region.lo[k], target.position[k]);
        region.hi[k] = std::max(region.hi[k], target.position[k]);
      }
      region.accel_limit = std::min(region.accel_limit, target.accel_limit);
    }
    if (any) out.push_back(region);
  }
  return out;
}

// ---------------------------------------------------------------- the exchange

void EssentialTree::import(const Communicator& comm, const std::vector<TargetRegion>& my_regions,
                           const Criterion& criterion) {
  tree_.nodes.resize(base_nodes_);
  tree_.particles.resize(base_particles_);
  for (std::size_t t : foreign_leaves_) {
    WalkNode& w = tree_.nodes[top_walk_index(t)];
    w.first_child = -1;
    w.child_count = 0;
    w.first_particle = 0;
    w.particle_count = 0;
  }
  counts_.imported_nodes = counts_.imported_particles = counts_.exported_nodes = counts_.exported_particles = 0;
  if (comm.size() == 1 || top_.empty()) return;

  std::vector<std::size_t> offsets;
  const std::vector<std::byte> all_regions = all_gather_bytes(
      comm, std::as_bytes(std::span<const TargetRegion>(my_regions)), offsets);

  std::vector<std::byte> send;
  std::vector<std::size_t> send_counts(comm.size(), 0);
  for (int r = 0; r < comm.size(); ++r) {
    const std::size_t count = (offsets[r + 1] - offsets[r]) / sizeof(TargetRegion);
    if (r == comm.rank() || count == 0) continue;
    std::vector<TargetRegion> regions(count);
    std::memcpy(regions.data(), all_regions.data() + offsets[r], count * sizeof(TargetRegion));
    std::vector<std::int32_t> boxes(count);
    std::iota(boxes.begin(), boxes.end(), 0);
    const std::size_t before = send.size();
    export_top(0, boxes, regions, criterion, comm.rank(), send);
    send_counts[r] = send.size() - before;
  }

  std::vector<std::size_t> received_counts;
  const std::vector<std::byte> received = comm.all_to_all_bytes(send, send_counts, received_counts);
  for (std::size_t at = 0; at < received.size();) {
    const SubtreeHeader header = read<SubtreeHeader>(received, at);
    const std::int32_t node_base = static_cast<std::int32_t>(tree_.nodes.size());
    const std::uint32_t particle_base = static_cast<std::uint32_t>(tree_.particles.size());
    for (std::uint32_t k = 0; k < header.nodes; ++k) {
      const ExportNode e = read<ExportNode>(received, at);
      WalkNode w = make_walk_node(e.moments, mapping_);
      if (e.child_count > 0) {
        w.first_child = node_base + e.first_child;
        w.child_count = e.child_count;
      } else if (e.particle_count > 0) {
        w.first_particle = particle_base + e.first_particle;
        w.particle_count = e.particle_count;
      }
      tree_.nodes.push_back(w);
    }
    for (std::uint32_t k = 0; k < header.particles; ++k) {
      const ExportParticle p = read<ExportParticle>(received, at);
      tree_.particles.push_back({p.position, p.mass, p.support, kNotLocal});
    }
    // The subtree's first node is the top leaf itself: it lends the leaf its inside.
    WalkNode& leaf = tree_.nodes[top_walk_index(header.top)];
    const WalkNode& root = tree_.nodes[node_base];
    leaf.first_child = root.first_child;
    leaf.child_count = root.child_count;
    leaf.first_particle = root.first_particle;
    leaf.particle_count = root.particle_count;
    counts_.imported_nodes += header.nodes;
    counts_.imported_particles += header.particles;
  }
}

// Walks the top with the boxes that may open each node; at this rank's own top leaves,
// hands over to export_subtree.
void EssentialTree::export_top(std::size_t t, const std::vector<std::int32_t>& boxes,
                               std::span<const TargetRegion> regions, const Criterion& criterion, int me,
                               std::vector<std::byte>& out) {
  std::vector<std::int32_t> opening;
  filter_boxes(tree_.nodes[top_walk_index(t)], boxes, regions, criterion, opening);
  if (opening.empty()) return;  // accepted whole by every target of these boxes
  const TopNode& node = top_[t];
  if (node.kind == Kind::Inner) {
    for (int c = 0; c < node.child_count; ++c)
      export_top(static_cast<std::size_t>(node.first_child + c), opening, regions, criterion, me, out);
  } else if (node.kind == Kind::OwnedLeaf && node.owner == me) {
    export_subtree(t, opening, regions, criterion, out);
  }
}

// Breadth first from a top leaf the boxes open: every child of an opened node is sent
// (each with the boxes that may open it in turn), particles only for leaves some box
// opens, nothing of the inside of a node no box opens.
void EssentialTree::export_subtree(std::size_t t, const std::vector<std::int32_t>& boxes,
                                   std::span<const TargetRegion> regions, const Criterion& criterion,
                                   std::vector<std::byte>& out) {
  struct Entry {
    std::int32_t source;       // walk node
    std::size_t begin, end;    // its boxes in `pool`
  };
  std::vector<std::int32_t> pool(boxes.begin(), boxes.end());
  std::vector<Entry> entries = {{top_walk_index(t), 0, pool.size()}};
  std::vector<ExportNode> nodes;
  std::vector<ExportParticle> particles;
  std::vector<std::int32_t> opening;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry entry = entries[i];
    const WalkNode& source = tree_.nodes[entry.source];
    ExportNode e{source.moments, -1, 0, 0, 0};
    if (entry.end > entry.begin) {
      if (source.child_count > 0) {
        e.first_child = static_cast<std::int32_t>(entries.size());
        e.child_count = source.child_count;
        for (std::int32_t c = 0; c < source.child_count; ++c) {
          opening.clear();
          filter_boxes(tree_.nodes[source.first_child + c],
                       std::span<const std::int32_t>(pool).subspan(entry.begin, entry.end - entry.begin), regions,
                       criterion, opening);
          const std::size_t begin = pool.size();
          pool.insert(pool.end(), opening.begin(), opening.end());
          entries.push_back({source.first_child + c, begin, pool.size()});
        }
      } else if (source.particle_count > 0) {
        e.first_particle = static_cast<std::uint32_t>(particles.size());
        e.particle_count = source.particle_count;
        for (std::uint32_t k = source.first_particle; k < source.first_particle + source.particle_count; ++k) {
          const WalkParticle& p = tree_.particles[k];
          particles.push_back({p.position, p.mass, p.support});
        }
      }
    }
    nodes.push_back(e);
  }
  append(out, SubtreeHeader{static_cast<std::int32_t>(t), static_cast<std::uint32_t>(nodes.size()),
                            static_cast<std::uint32_t>(particles.size())});
  const std::size_t at = out.size();
  out.resize(at + nodes.size() * sizeof(ExportNode) + particles.size() * sizeof(ExportParticle));
  std::memcpy(out.data() + at, nodes.data(), nodes.size() * sizeof(ExportNode));
  if (!particles.empty())
    std::memcpy(out.data() + at + nodes.size() * sizeof(ExportNode), particles.data(),
                particles.size() * sizeof(ExportParticle));
  counts_.exported_nodes += nodes.size();
  counts_.exported_particles += particles.size();
}

}  // namespace virial::gravity
