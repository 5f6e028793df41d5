#include "virial/io/snapshot.hpp"

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "hdf5_util.hpp"
#include "virial/core/errors.hpp"
#include "virial/core/log.hpp"

namespace virial {
namespace fs = std::filesystem;

namespace {

std::string three_digits(int number) { return format("%03d", number); }

// Fault injection for the crash-safety test: VIRIAL_FAULT_KILL_DURING_SNAPSHOT=N kills
// rank 0 with SIGKILL after the first dataset of snapshot N is written.
bool kill_requested(int number) {
  const char* env = std::getenv("VIRIAL_FAULT_KILL_DURING_SNAPSHOT");
  return env != nullptr && std::atoi(env) == number;
}

void write_parameters(hid_t file, const ParameterSet& params) {
  h5::Handle group(H5Gcreate2(file, "Parameters", H5P_DEFAULT, h5::group_create_plist(), H5P_DEFAULT));
  for (const ParameterEntry& e : params.entries()) {
    switch (e.type) {
      case KeyType::Integer: h5::write_attribute(group, e.name, static_cast<std::int64_t>(params.integer(e.name))); break;
      case KeyType::Real: h5::write_attribute(group, e.name, params.real(e.name)); break;
      case KeyType::Reals: {
        auto values = params.reals(e.name);
        if (values.size() == 1) h5::write_attribute(group, e.name, values[0]);
        else h5::write_attribute(group, e.name, values);
        break;
      }
      case KeyType::Text: h5::write_attribute(group, e.name, params.text(e.name)); break;
      case KeyType::Words: {
        std::string joined;
        for (const auto& w : params.words(e.name)) joined += (joined.empty() ? "" : " ") + w;
        h5::write_attribute(group, e.name, joined);
        break;
      }
    }
  }
}

}  // namespace

std::string snapshot_name(const std::string& base, int number, int num_files) {
  return num_files == 1 ? base + "_" + three_digits(number) + ".hdf5" : "snapdir_" + three_digits(number);
}

std::string write_snapshot(const Communicator& comm, const ParticleStore& store, const SnapshotContent& content,
                           const std::string& output_dir, const std::string& base, int number, int num_files) {
  h5::silence_errors();
  if (num_files < 1 || num_files > comm.size())
    throw ConfigError(format("NumFilesPerSnapshot %d: must be between 1 and the number of ranks (%d)", num_files,
                             comm.size()));
  const std::string final_path = (fs::path(output_dir) / snapshot_name(base, number, num_files)).string();
  const std::string temporary_path = final_path + ".tmp";
  const int file_index = comm.rank() * num_files / comm.size();
  std::string file_path = num_files == 1
                              ? temporary_path
                              : (fs::path(temporary_path) / (base + "_" + three_digits(number) + "." +
                                                             std::to_string(file_index) + ".hdf5")).string();
  if (comm.is_root() && num_files > 1) {
    fs::remove_all(temporary_path);
    fs::create_directories(temporary_path);
  }
  comm.barrier();

  MPI_Comm file_comm_raw;
  MPI_Comm_split(comm.raw(), file_index, comm.rank(), &file_comm_raw);
  Communicator file_comm(file_comm_raw);

  // Counts per type: this rank, this file, all files; and this rank's offset in the file.
  const auto types = store.get<std::int32_t>(store.core().type);
  std::vector<std::uint64_t> local(kParticleTypes, 0);
  for (auto t : types) ++local[t];
  std::vector<std::uint64_t> in_file = local, total = local, offset(kParticleTypes);
  file_comm.sum_in_place(std::span<std::uint64_t>(in_file));
  comm.sum_in_place(std::span<std::uint64_t>(total));
  for (int t = 0; t < kParticleTypes; ++t) offset[t] = file_comm.exclusive_prefix_sum(local[t]);

  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fapl_mpio(fapl, file_comm.raw(), MPI_INFO_NULL);
  h5::Handle file(H5Fcreate(file_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  if (!file.valid()) throw InputError(file_path + ": cannot create the snapshot file; check OutputDir");

  const ParameterSet& params = *content.parameters;
  {
    h5::Handle header(H5Gcreate2(file, "Header", H5P_DEFAULT, h5::group_create_plist(), H5P_DEFAULT));
    h5::write_attribute(header, "NumPart_ThisFile", in_file);
    h5::write_attribute(header, "NumPart_Total", total);
    std::vector<std::uint64_t> high(kParticleTypes);
    for (int t = 0; t < kParticleTypes; ++t) high[t] = total[t] >> 32;
    h5::write_attribute(header, "NumPart_Total_HighWord", high);
    h5::write_attribute(header, "MassTable", std::vector<double>(kParticleTypes, 0.0));
    h5::write_attribute(header, "Time", content.time);
    h5::write_attribute(header, "Redshift", content.redshift);
    if (content.box_size.size() == 1) h5::write_attribute(header, "BoxSize", content.box_size[0]);
    else h5::write_attribute(header, "BoxSize", content.box_size);
    h5::write_attribute(header, "NumFilesPerSnapshot", num_files);
    h5::write_attribute(header, "Omega0", params.real("Omega0"));
    h5::write_attribute(header, "OmegaLambda", params.real("OmegaLambda"));
    h5::write_attribute(header, "OmegaBaryon", params.real("OmegaBaryon"));
    h5::write_attribute(header, "HubbleParam", params.real("HubbleParam"));
    h5::write_attribute(header, "Hubble", params.real("Hubble"));
    h5::write_attribute(header, "UnitLength_in_cm", params.real("UnitLength_in_cm"));
    h5::write_attribute(header, "UnitMass_in_g", params.real("UnitMass_in_g"));
    h5::write_attribute(header, "UnitVelocity_in_cm_per_s", params.real("UnitVelocity_in_cm_per_s"));
    h5::write_attribute(header, "Flag_Entropy_ICs", 0);
    h5::write_attribute(header, "Flag_DoublePrecision", 1);
    h5::write_attribute(header, "Flag_Sfr", 0);
    h5::write_attribute(header, "Flag_Cooling", 0);
    h5::write_attribute(header, "Flag_Feedback", 0);
    h5::write_attribute(header, "Dimension", static_cast<int>(params.integer("NumDimensions")));
    h5::write_attribute(header, "Code", std::string("virial ") + VIRIAL_VERSION);
  }
  write_parameters(file, params);

  h5::Handle transfer(H5Pcreate(H5P_DATASET_XFER));
  H5Pset_dxpl_mpio(transfer, H5FD_MPIO_COLLECTIVE);
  std::vector<std::byte> buffer;
  bool first_dataset = true;
  for (int t = 0; t < kParticleTypes; ++t) {
    if (in_file[t] == 0) continue;
    h5::Handle group(H5Gcreate2(file, ("PartType" + std::to_string(t)).c_str(), H5P_DEFAULT,
                                h5::group_create_plist(), H5P_DEFAULT));
    for (FieldId f = 0; f < store.field_count(); ++f) {
      const FieldInfo& field = store.info(f);
      if (!(field.flags & field_flags::snapshot) || (field.scope == FieldScope::Gas && t != 0)) continue;
      const std::size_t es = element_size(field.type);
      auto source = content.overrides.count(f) ? content.overrides.at(f).data() : store.raw(f);
      // This rank's rows of type t, in store order.
      buffer.resize(local[t] * es);
      std::size_t row = 0;
      for (std::size_t i = 0; i < store.length(f); ++i)
        if (types[i] == t) std::memcpy(buffer.data() + es * row++, source + es * i, es);
      const int columns = components(field.type);
      hsize_t dims[2] = {in_file[t], static_cast<hsize_t>(columns)};
      h5::Handle file_space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr));
      h5::Handle dataset(H5Dcreate2(group, field.name.c_str(), h5::memory_type(field.type), file_space, H5P_DEFAULT,
                                    h5::dataset_create_plist(), H5P_DEFAULT));
      hsize_t start[2] = {offset[t], 0}, rows[2] = {local[t], static_cast<hsize_t>(columns)};
      hsize_t memory_dims[2] = {std::max<hsize_t>(local[t], 1), static_cast<hsize_t>(columns)};
      h5::Handle memory_space(H5Screate_simple(columns == 1 ? 1 : 2, memory_dims, nullptr));
      if (local[t] > 0) {
        H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, rows, nullptr);
      } else {
        H5Sselect_none(file_space);
        H5Sselect_none(memory_space);
      }
      if (H5Dwrite(dataset, h5::memory_type(field.type), memory_space, file_space, transfer,
                   local[t] > 0 ? static_cast<const void*>(buffer.data()) : nullptr) < 0)
        throw InputError(file_path + ": writing PartType" + std::to_string(t) + "/" + field.name + " failed");
      if (first_dataset && comm.is_root() && kill_requested(number)) {
        std::raise(SIGKILL);
      }
      first_dataset = false;
    }
  }
  file = h5::Handle();
  fapl = h5::Handle();
  MPI_Comm_free(&file_comm_raw);
  comm.barrier();
  if (comm.is_root()) {
    std::error_code ignored;
    fs::remove_all(final_path, ignored);
    fs::rename(temporary_path, final_path);
  }
  comm.barrier();
  return final_path;
}

}  // namespace virial
