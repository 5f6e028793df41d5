// Domain decomposition along the Peano-Hilbert curve: every particle gets a key, the
// key range is cut into one contiguous piece per rank so that each holds an equal share
// of the measured work (WorkCost; 1 per particle until forces exist), every field
// flagged `exchange` moves with its particle (MPI_Alltoallv), and each rank sorts its
// particles by key (gas first), so neighbours sit near each other in memory.
#pragma once
#include <cstdint>
#include <vector>

#include "virial/core/box.hpp"
#include "virial/core/communicator.hpp"
#include "virial/core/particles.hpp"
#include "virial/domain/peano_hilbert.hpp"

namespace virial {

class Domain {
 public:
  Domain(const Communicator& comm, const Box& box) : comm_(comm), box_(box) {}

  void decompose(ParticleStore& store);

  // size()+1 keys: rank r holds the keys in [boundaries[r], boundaries[r+1]).
  const std::vector<std::uint64_t>& key_boundaries() const { return boundaries_; }
  const HilbertMapping& mapping() const { return mapping_; }
  int decompositions() const { return count_; }

 private:
  void update_mapping(const ParticleStore& store);
  void compute_keys(ParticleStore& store) const;
  void split_key_range(const ParticleStore& store);
  void exchange(ParticleStore& store) const;

  const Communicator& comm_;
  Box box_;
  HilbertMapping mapping_;
  std::vector<std::uint64_t> boundaries_;
  int count_ = 0;
};

// Sorts the local particles by (key, ID), gas first.
void sort_by_key(ParticleStore& store);

}  // namespace virial
