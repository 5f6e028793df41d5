// Snapshots in GADGET-4's HDF5 layout, written collectively by all ranks into one file
// (or NumFilesPerSnapshot files in snapdir_NNN/), always through a temporary name that is
// renamed when complete, so a crash never leaves a partial file under the final name.
#pragma once
#include <map>
#include <span>
#include <string>
#include <vector>

#include "virial/core/box.hpp"
#include "virial/core/communicator.hpp"
#include "virial/core/parameters.hpp"
#include "virial/core/particles.hpp"

namespace virial {

struct SnapshotContent {
  double time = 0;      // t, or the scale factor a in comoving runs
  double redshift = 0;
  std::vector<double> box_size;  // 1 value (cube) or 3
  const ParameterSet* parameters = nullptr;  // every effective key goes to /Parameters
  // Data to write instead of a field's stored values (positions drifted to the output
  // time, velocities predicted to it); one element per particle, in store order.
  std::map<FieldId, std::span<const std::byte>> overrides;
};

// Writes snapshot `number` as OUTPUT_DIR/BASE_NNN.hdf5 (num_files == 1) or
// OUTPUT_DIR/snapdir_NNN/BASE_NNN.K.hdf5; replaces an older one of the same number.
// num_files must not exceed the number of ranks. Returns the final path (file or folder).
// Collective.
std::string write_snapshot(const Communicator& comm, const ParticleStore& store, const SnapshotContent& content,
                           const std::string& output_dir, const std::string& base, int number, int num_files);

// "snapshot_007.hdf5" or "snapdir_007".
std::string snapshot_name(const std::string& base, int number, int num_files);

}  // namespace virial
