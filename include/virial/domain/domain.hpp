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

  // Recomputes keys; when every particle still lies in its rank's key range and the work
  // is balanced within `tolerance`, nothing moves (returns false); otherwise the key
  // range is cut anew and particles are exchanged and sorted (returns true).
  bool decompose(ParticleStore& store, double tolerance = 0.05);

  // size()+1 keys: rank r holds the keys in [boundaries[r], boundaries[r+1]).
  const std::vector<std::uint64_t>& key_boundaries() const { return boundaries_; }
  const HilbertMapping& mapping() const { return mapping_; }
  int decompositions() const { return count_; }
  // The mapping and the cuts, for restart files (a restarted run must cut where the
  // stopped one did, or it would order particles, and sums, differently).
  std::vector<double> save_state() const;
  void restore_state(const std::vector<double>& state);

 private:
  void update_mapping(const ParticleStore& store);
  void compute_keys(ParticleStore& store) const;
  void split_key_range(const ParticleStore& store);
  bool still_balanced(const ParticleStore& store, double tolerance) const;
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
