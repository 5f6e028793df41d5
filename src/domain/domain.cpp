#include "virial/domain/domain.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <numeric>

namespace virial {

void sort_by_key(ParticleStore& store) {
  auto keys = store.get<std::uint64_t>(store.core().key);
  auto ids = store.get<std::uint64_t>(store.core().id);
  std::vector<std::size_t> order(store.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto by_key = [&](std::size_t a, std::size_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : ids[a] < ids[b];
  };
  std::sort(order.begin(), order.begin() + store.gas_count(), by_key);
  std::sort(order.begin() + store.gas_count(), order.end(), by_key);
  store.permute(order);
}

std::vector<double> Domain::save_state() const {
  std::vector<double> state = {mapping_.origin.x, mapping_.origin.y, mapping_.origin.z, mapping_.side};
  for (auto b : boundaries_) {
    double d;
    std::memcpy(&d, &b, sizeof d);  // keys kept bit for bit
    state.push_back(d);
  }
  return state;
}

void Domain::restore_state(const std::vector<double>& state) {
  mapping_.origin = {state.at(0), state.at(1), state.at(2)};
  mapping_.side = state.at(3);
  boundaries_.resize(state.size() - 4);
  for (std::size_t k = 4; k < state.size(); ++k) std::memcpy(&boundaries_[k - 4], &state[k], sizeof(double));
}

void Domain::update_mapping(const ParticleStore& store) {
  if (box_.periodic) {
    mapping_.origin = {0, 0, 0};
    mapping_.side = std::max({box_.size.x, box_.size.y, box_.size.z});
    return;
  }
  // Open boundaries: a cube around all particles, a little larger so none sits on the
  // upper edge.
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (const Vec3& p : store.get<Vec3>(store.core().position))
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  comm_.min_in_place(std::span<double>(lo, 3));
  comm_.max_in_place(std::span<double>(hi, 3));
  double side = 0;
  for (int k = 0; k < 3; ++k) side = std::max(side, hi[k] - lo[k]);
  if (!(side > 0)) side = 1;  // a single particle, or all at one point
  side *= 1.001;
  for (int k = 0; k < 3; ++k) mapping_.origin[k] = 0.5 * (lo[k] + hi[k]) - 0.5 * side;
  mapping_.side = side;
}

void Domain::compute_keys(ParticleStore& store) const {
  auto pos = store.get<Vec3>(store.core().position);
  auto keys = store.get<std::uint64_t>(store.core().key);
  for (std::size_t i = 0; i < store.size(); ++i) keys[i] = mapping_.key(pos[i]);
}

void Domain::split_key_range(const ParticleStore& store) {
  const int ranks = comm_.size();
  auto keys_field = store.get<std::uint64_t>(store.core().key);
  auto cost_field = store.get<double>(store.core().cost);
  // All local particles merged in key order, with the running cost.
  std::vector<std::size_t> order(store.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return keys_field[a] < keys_field[b]; });
  std::vector<std::uint64_t> keys(order.size());
  std::vector<double> cost_below(order.size() + 1, 0.0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    keys[k] = keys_field[order[k]];
    cost_below[k + 1] = cost_below[k] + cost_field[order[k]];
  }
  const double total = comm_.sum(cost_below.back());

  // Bisection on the key for all R-1 cuts at once: cut r is the smallest key below
  // which at least r/R of the total cost lies. 64 rounds of one small allreduce each.
  std::vector<std::uint64_t> lo(ranks - 1, 0), hi(ranks - 1, std::uint64_t{1} << 63);
  std::vector<double> below(ranks - 1);
  for (int round = 0; round < 64; ++round) {
    for (int r = 0; r < ranks - 1; ++r) {
      std::uint64_t mid = lo[r] + (hi[r] - lo[r]) / 2;
      std::size_t n = std::lower_bound(keys.begin(), keys.end(), mid) - keys.begin();
      below[r] = cost_below[n];
    }
    comm_.sum_in_place(std::span<double>(below));
    for (int r = 0; r < ranks - 1; ++r) {
      std::uint64_t mid = lo[r] + (hi[r] - lo[r]) / 2;
      if (below[r] >= total * (r + 1) / ranks) hi[r] = mid;
      else lo[r] = mid;
    }
  }
  boundaries_.assign(ranks + 1, 0);
  boundaries_[ranks] = std::numeric_limits<std::uint64_t>::max();
  for (int r = 0; r < ranks - 1; ++r) boundaries_[r + 1] = hi[r];
}

void Domain::exchange(ParticleStore& store) const {
  const int ranks = comm_.size();
  auto keys = store.get<std::uint64_t>(store.core().key);
  auto destination = [&](std::size_t i) {
    return static_cast<int>(std::upper_bound(boundaries_.begin() + 1, boundaries_.end() - 1, keys[i]) -
                            (boundaries_.begin() + 1));
  };
  // Gas and the other particles travel in two exchanges, since gas carries more fields.
  std::vector<std::byte> received[2];
  std::size_t arrived[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    const bool gas = pass == 0;
    const std::size_t begin = gas ? 0 : store.gas_count(), end = gas ? store.gas_count() : store.size();
    const std::size_t bytes = store.packed_size(gas, field_flags::exchange);
    std::vector<std::size_t> counts(ranks, 0);
    std::vector<int> dest(end - begin);
    for (std::size_t i = begin; i < end; ++i) counts[dest[i - begin] = destination(i)] += bytes;
    std::vector<std::size_t> offset(ranks, 0);
    for (int r = 1; r < ranks; ++r) offset[r] = offset[r - 1] + counts[r - 1];
    std::vector<std::byte> send(offset.back() + counts.back());
    for (std::size_t i = begin; i < end; ++i) {
      int r = dest[i - begin];
      store.pack(i, field_flags::exchange, send.data() + offset[r]);
      offset[r] += bytes;
    }
    std::vector<std::size_t> receive_counts;
    received[pass] = comm_.all_to_all_bytes(send, counts, receive_counts);
    arrived[pass] = bytes ? received[pass].size() / bytes : 0;
  }
  store.resize(arrived[0], arrived[0] + arrived[1]);
  const std::size_t gas_bytes = store.packed_size(true, field_flags::exchange);
  const std::size_t other_bytes = store.packed_size(false, field_flags::exchange);
  for (std::size_t i = 0; i < arrived[0]; ++i)
    store.unpack(i, field_flags::exchange, received[0].data() + i * gas_bytes);
  for (std::size_t i = 0; i < arrived[1]; ++i)
    store.unpack(arrived[0] + i, field_flags::exchange, received[1].data() + i * other_bytes);
}

bool Domain::still_balanced(const ParticleStore& store, double tolerance) const {
  if (boundaries_.empty()) return false;
  int outside = 0;
  for (auto key : store.get<std::uint64_t>(store.core().key))
    if (key < boundaries_[comm_.rank()] || key >= boundaries_[comm_.rank() + 1]) outside = 1;
  double work = 0;
  for (double c : store.get<double>(store.core().cost)) work += c;
  const double mean = comm_.sum(work) / comm_.size();
  return !comm_.any(outside != 0) && comm_.max(work) <= (1 + tolerance) * mean;
}

bool Domain::decompose(ParticleStore& store, double tolerance) {
  // The cuts can stay when the key mapping does: always in a periodic box; with open
  // boundaries while every particle is still inside the mapped cube.
  bool inside = true;
  if (!box_.periodic && !boundaries_.empty())
    for (const Vec3& p : store.get<Vec3>(store.core().position))
      for (int k = 0; k < 3; ++k)
        if (!(p[k] >= mapping_.origin[k] && p[k] < mapping_.origin[k] + mapping_.side)) inside = false;
  const bool keep_mapping = !boundaries_.empty() && !comm_.any(!inside);
  if (!keep_mapping) update_mapping(store);
  compute_keys(store);
  if (keep_mapping && still_balanced(store, tolerance)) return false;
  // The mapping changes only when particles leave its cube, never because of the load
  // balance: the trees built from it (and so the forces) do not depend on the rank count.
  split_key_range(store);
  exchange(store);
  sort_by_key(store);
  ++count_;
  return true;
}

}  // namespace virial
