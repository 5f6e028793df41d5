// Restart files: one binary file per rank in OUTPUT_DIR/restartfiles/, holding named
// records (the run's state and every field flagged `restart`). A set is written into
// restartfiles.tmp/ and swapped in only when every rank has finished, so a crash while
// writing leaves the previous set intact. A restart needs the same number of ranks.
#pragma once
#include <cstddef>
#include <cstring>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "virial/core/communicator.hpp"
#include "virial/core/particles.hpp"

namespace virial {

class RestartArchive {
 public:
  void put(const std::string& name, const void* data, std::size_t bytes);
  template <class T> void put_value(const std::string& name, const T& value) { put(name, &value, sizeof(T)); }
  bool has(const std::string& name) const { return records_.count(name) != 0; }
  std::span<const std::byte> get(const std::string& name) const;  // throws InputError when absent
  template <class T> T value(const std::string& name) const {
    auto bytes = get(name);
    if (bytes.size() != sizeof(T)) throw std::runtime_error("restart record '" + name + "' has the wrong size");
    T out;
    std::memcpy(&out, bytes.data(), sizeof(T));
    return out;
  }

  void put_particles(const ParticleStore& store);  // counts and every restart field
  void get_particles(ParticleStore& store) const;  // throws when a registered field is absent

  // Collective: writes this rank's archive into the set in OUTPUT_DIR/restartfiles/.
  void save(const Communicator& comm, const std::string& output_dir) const;
  // Collective: reads this rank's archive; checks the format version and rank count.
  static RestartArchive load(const Communicator& comm, const std::string& output_dir);

 private:
  std::map<std::string, std::vector<std::byte>> records_;
};

}  // namespace virial
