#include "virial/io/restart.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"

namespace virial {
namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'V', 'I', 'R', 'I', 'A', 'L', 'R', 'S'};
constexpr std::uint32_t kFormatVersion = 1;

std::string rank_file(const fs::path& dir, int rank) { return (dir / ("restart." + std::to_string(rank))).string(); }
}  // namespace

void RestartArchive::put(const std::string& name, const void* data, std::size_t bytes) {
  auto& record = records_[name];
  record.resize(bytes);
  if (bytes) std::memcpy(record.data(), data, bytes);
}

std::span<const std::byte> RestartArchive::get(const std::string& name) const {
  auto it = records_.find(name);
  if (it == records_.end())
    throw InputError("restart files: record '" + name + "' is missing (written by another version?)");
  return it->second;
}

void RestartArchive::put_particles(const ParticleStore& store) {
  put_value<std::uint64_t>("particles.gas", store.gas_count());
  put_value<std::uint64_t>("particles.total", store.size());
  for (FieldId f = 0; f < store.field_count(); ++f) {
    const FieldInfo& field = store.info(f);
    if (field.flags & field_flags::restart)
      put("field." + field.name, store.raw(f), store.length(f) * element_size(field.type));
  }
}

void RestartArchive::get_particles(ParticleStore& store) const {
  store.resize(value<std::uint64_t>("particles.gas"), value<std::uint64_t>("particles.total"));
  for (FieldId f = 0; f < store.field_count(); ++f) {
    const FieldInfo& field = store.info(f);
    if (!(field.flags & field_flags::restart)) continue;
    auto bytes = get("field." + field.name);
    if (bytes.size() != store.length(f) * element_size(field.type))
      throw InputError("restart files: field '" + field.name + "' has the wrong size");
    std::memcpy(store.raw(f), bytes.data(), bytes.size());
  }
}

void RestartArchive::save(const Communicator& comm, const std::string& output_dir) const {
  const fs::path final_dir = fs::path(output_dir) / "restartfiles";
  const fs::path temporary_dir = fs::path(output_dir) / "restartfiles.tmp";
  if (comm.is_root()) {
    fs::remove_all(temporary_dir);
    fs::create_directories(temporary_dir);
  }
  comm.barrier();
  std::string problem;
  {
    std::ofstream out(rank_file(temporary_dir, comm.rank()), std::ios::binary | std::ios::trunc);
    auto write_u64 = [&](std::uint64_t v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
    out.write(kMagic, sizeof kMagic);
    out.write(reinterpret_cast<const char*>(&kFormatVersion), sizeof kFormatVersion);
    write_u64(static_cast<std::uint64_t>(comm.size()));
    write_u64(records_.size());
    for (const auto& [name, bytes] : records_) {
      write_u64(name.size());
      out.write(name.data(), static_cast<std::streamsize>(name.size()));
      write_u64(bytes.size());
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    out.flush();
    if (!out) problem = "cannot write restart file " + rank_file(temporary_dir, comm.rank()) + " (disk full?)";
  }
  if (std::string first = comm.first_nonempty(problem); !first.empty()) throw InputError(first);
  if (comm.is_root()) {
    // Swap the complete set in: the old one is removed only after the new one is in place.
    const fs::path old_dir = fs::path(output_dir) / "restartfiles.old";
    fs::remove_all(old_dir);
    if (fs::exists(final_dir)) fs::rename(final_dir, old_dir);
    fs::rename(temporary_dir, final_dir);
    fs::remove_all(old_dir);
  }
  comm.barrier();
}

RestartArchive RestartArchive::load(const Communicator& comm, const std::string& output_dir) {
  const fs::path dir = fs::path(output_dir) / "restartfiles";
  RestartArchive archive;
  std::string problem;
  const std::string path = rank_file(dir, comm.rank());
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    problem = path + ": no restart file; restart (flag 1) needs the files a stopped run wrote in OutputDir";
  } else {
    char magic[8];
    std::uint32_t version = 0;
    std::uint64_t ranks = 0, count = 0;
    in.read(magic, sizeof magic);
    in.read(reinterpret_cast<char*>(&version), sizeof version);
    in.read(reinterpret_cast<char*>(&ranks), sizeof ranks);
    in.read(reinterpret_cast<char*>(&count), sizeof count);
    if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
      problem = path + ": not a virial restart file";
    } else if (version != kFormatVersion) {
      problem = format("%s: restart format %u, this virial reads format %u", path.c_str(), version, kFormatVersion);
    } else if (ranks != static_cast<std::uint64_t>(comm.size())) {
      problem = format("%s: written by %llu ranks; restart with mpirun -np %llu", path.c_str(),
                       static_cast<unsigned long long>(ranks), static_cast<unsigned long long>(ranks));
    } else {
      for (std::uint64_t r = 0; r < count && in; ++r) {
        std::uint64_t name_size = 0, bytes = 0;
        in.read(reinterpret_cast<char*>(&name_size), sizeof name_size);
        if (!in || name_size > 4096) break;
        std::string name(name_size, '\0');
        in.read(name.data(), static_cast<std::streamsize>(name_size));
        in.read(reinterpret_cast<char*>(&bytes), sizeof bytes);
        if (!in) break;
        std::vector<std::byte> data(bytes);
        in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(bytes));
        archive.records_[name] = std::move(data);
      }
      if (!in || archive.records_.size() != count) problem = path + ": truncated restart file";
    }
  }
  if (std::string first = comm.first_nonempty(problem); !first.empty()) throw InputError(first);
  return archive;
}

}  // namespace virial
