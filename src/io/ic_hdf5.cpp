// ICFormat 3: GADGET's HDF5 layout, read by hyperslab (HDF5 converts any float/int width);
// and the serial writer and glass reader of the IC generators.
#include <algorithm>
#include <filesystem>

#include "hdf5_util.hpp"
#include "ic_format.hpp"
#include "virial/core/errors.hpp"

namespace virial {
namespace fs = std::filesystem;

namespace {

std::string group_name(int type) { return "PartType" + std::to_string(type); }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Opens a file read-only, or throws a message that says why not.
h5::Handle open_for_reading(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": file not found");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError(path + ": not an HDF5 file (ICFormat 3 is GADGET's HDF5 layout; set ICFormat 1 or 2 for "
                            "GADGET's binary formats)");
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!file.valid()) throw InputError(path + ": cannot be opened as HDF5 (truncated or corrupt?)");
  return file;
}

std::array<std::uint64_t, kParticleTypes> six_counts(hid_t header, const std::string& name,
                                                     const std::string& path) {
  auto values = h5::read_attribute_u64(header, name);
  if (values.size() != kParticleTypes)
    throw InputError(path + ": /Header attribute " + name + " has " + std::to_string(values.size()) +
                     " entries, expected 6");
  std::array<std::uint64_t, kParticleTypes> out{};
  std::copy(values.begin(), values.end(), out.begin());
  return out;
}

class Hdf5Format final : public InitialConditionsFormat {
 public:
  std::vector<std::string> resolve(const std::string& init_cond_file) const override;
  void inspect(InitialConditionsInfo& info, const ParticleStore& store) override;
  void read_rows(const InitialConditionsInfo& info, std::size_t file, int type, const FieldInfo& field,
                 std::uint64_t first, std::uint64_t count, std::byte* target) const override;
};

std::vector<std::string> Hdf5Format::resolve(const std::string& init_cond_file) const {
  h5::silence_errors();
  std::string single = ends_with(init_cond_file, ".hdf5") ? init_cond_file : init_cond_file + ".hdf5";
  std::string base = ends_with(init_cond_file, ".hdf5") ? init_cond_file.substr(0, init_cond_file.size() - 5)
                                                        : init_cond_file;
  std::string first = base + ".0.hdf5";
  // As GADGET-4 (IO_Def::find_files): a set NAME.0.hdf5 ... comes before a single NAME.hdf5.
  if (!fs::exists(first)) {
    if (fs::exists(single)) return {single};
    throw InputError("InitCondFile '" + init_cond_file + "': neither " + first + " nor " + single +
                     " exists; check the path (given without the .hdf5 suffix, as in GADGET-4)");
  }
  h5::Handle file = open_for_reading(first);
  h5::Handle header(H5Gopen2(file, "Header", H5P_DEFAULT));
  if (!header.valid()) throw InputError(first + ": no /Header group");
  int files = 1;
  if (h5::has_attribute(header, "NumFilesPerSnapshot"))
    files = static_cast<int>(h5::read_attribute_doubles(header, "NumFilesPerSnapshot").at(0));
  if (files < 1) throw InputError(first + ": /Header NumFilesPerSnapshot must be at least 1");
  std::vector<std::string> names;
  for (int k = 0; k < files; ++k) names.push_back(base + "." + std::to_string(k) + ".hdf5");
  return names;
}

void Hdf5Format::inspect(InitialConditionsInfo& info, const ParticleStore& store) {
  h5::silence_errors();
  bool first = true;
  for (const std::string& path : info.files) {
    h5::Handle file = open_for_reading(path);
    h5::Handle header(H5Gopen2(file, "Header", H5P_DEFAULT));
    if (!header.valid()) throw InputError(path + ": no /Header group; not a GADGET HDF5 IC file");
    for (const char* required : {"NumPart_ThisFile", "NumPart_Total"})
      if (!h5::has_attribute(header, required))
        throw InputError(path + ": /Header has no attribute " + std::string(required));
    auto this_file = six_counts(header, "NumPart_ThisFile", path);
    if (first) {
      auto total = six_counts(header, "NumPart_Total", path);
      if (h5::has_attribute(header, "NumPart_Total_HighWord")) {
        auto high = six_counts(header, "NumPart_Total_HighWord", path);
        for (int t = 0; t < kParticleTypes; ++t)
          if (total[t] < (std::uint64_t{1} << 32)) total[t] += high[t] << 32;
      }
      info.total = total;
      if (h5::has_attribute(header, "MassTable")) {
        auto mt = h5::read_attribute_doubles(header, "MassTable");
        if (mt.size() != kParticleTypes) throw InputError(path + ": /Header MassTable must have 6 entries");
        std::copy(mt.begin(), mt.end(), info.mass_table.begin());
      }
      if (h5::has_attribute(header, "Time")) info.time = h5::read_attribute_doubles(header, "Time").at(0);
      if (h5::has_attribute(header, "BoxSize")) info.box_size = h5::read_attribute_doubles(header, "BoxSize");
      if (h5::has_attribute(header, "Flag_Entropy_ICs"))
        info.flag_entropy = static_cast<int>(h5::read_attribute_doubles(header, "Flag_Entropy_ICs").at(0));
    }
    info.per_file.push_back(this_file);
    for (int t = 0; t < kParticleTypes; ++t) {
      if (this_file[t] == 0) continue;
      const std::string group_path = "/" + group_name(t);
      if (!h5::exists(file, group_name(t)))
        throw InputError(path + ": NumPart_ThisFile[" + std::to_string(t) + "] = " + std::to_string(this_file[t]) +
                         " but the group " + group_path + " is missing");
      h5::Handle group(H5Gopen2(file, group_name(t).c_str(), H5P_DEFAULT));
      std::vector<std::string> present;
      for (int f = 0; f < store.field_count(); ++f) {
        const FieldInfo& field = store.info(f);
        if (!field_applies(field, t)) continue;
        if (!h5::exists(group, field.name)) {
          if (required_in_ics(field, t, info))
            throw InputError(path + ": dataset " + group_path + "/" + field.name + " is missing" +
                             (field.name == "Masses" ? " (and MassTable[" + std::to_string(t) + "] is 0)" : ""));
          continue;
        }
        h5::Handle dataset(H5Dopen2(group, field.name.c_str(), H5P_DEFAULT));
        h5::Handle space(H5Dget_space(dataset));
        int rank = H5Sget_simple_extent_ndims(space);
        hsize_t dims[2] = {0, 0};
        H5Sget_simple_extent_dims(space, dims, nullptr);
        int want_columns = components(field.type);
        bool shape_ok = want_columns == 3 ? (rank == 2 && dims[1] == 3) : (rank == 1 || (rank == 2 && dims[1] == 1));
        if (!shape_ok)
          throw InputError(path + ": dataset " + group_path + "/" + field.name + " has the wrong shape (expected (N" +
                           (want_columns == 3 ? ",3" : "") + "))");
        if (dims[0] != this_file[t])
          throw InputError(path + ": dataset " + group_path + "/" + field.name + " has " + std::to_string(dims[0]) +
                           " rows but NumPart_ThisFile[" + std::to_string(t) + "] = " + std::to_string(this_file[t]));
        present.push_back(field.name);
      }
      if (info.datasets[t].empty()) info.datasets[t] = present;
    }
    first = false;
  }
}

void Hdf5Format::read_rows(const InitialConditionsInfo& info, std::size_t file_index, int type,
                           const FieldInfo& field, std::uint64_t first, std::uint64_t count,
                           std::byte* target) const {
  const std::string& path = info.files[file_index];
  h5::Handle file = open_for_reading(path);
  h5::Handle group(H5Gopen2(file, group_name(type).c_str(), H5P_DEFAULT));
  if (!h5::exists(group, field.name)) return;
  h5::Handle dataset(H5Dopen2(group, field.name.c_str(), H5P_DEFAULT));
  h5::Handle file_space(H5Dget_space(dataset));
  int rank = H5Sget_simple_extent_ndims(file_space);
  hsize_t start[2] = {first, 0}, rows[2] = {count, static_cast<hsize_t>(components(field.type))};
  if (rank == 2 && components(field.type) == 1) rows[1] = 1;
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, rows, nullptr);
  h5::Handle memory_space(H5Screate_simple(rank, rows, nullptr));
  if (H5Dread(dataset, h5::memory_type(field.type), memory_space, file_space, H5P_DEFAULT, target) < 0)
    throw InputError(path + ": cannot read /" + group_name(type) + "/" + field.name);
}

}  // namespace

std::unique_ptr<InitialConditionsFormat> make_hdf5_ic_format() { return std::make_unique<Hdf5Format>(); }

GasPositions read_gas_positions(const std::string& path) {
  h5::silence_errors();
  h5::Handle file = open_for_reading(path);
  h5::Handle header(H5Gopen2(file, "Header", H5P_DEFAULT));
  if (!header.valid()) throw InputError(path + ": no /Header group");
  GasPositions out;
  out.box = h5::read_attribute_doubles(header, "BoxSize");
  h5::Handle dataset(H5Dopen2(file, "PartType0/Coordinates", H5P_DEFAULT));
  if (!dataset.valid()) throw InputError(path + ": no /PartType0/Coordinates");
  h5::Handle space(H5Dget_space(dataset));
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_ndims(space) != 2 || H5Sget_simple_extent_dims(space, dims, nullptr) < 0 || dims[1] != 3)
    throw InputError(path + ": /PartType0/Coordinates is not an N x 3 dataset");
  std::vector<double> flat(dims[0] * 3);
  if (dims[0] > 0 && H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()) < 0)
    throw InputError(path + ": cannot read /PartType0/Coordinates");
  out.position.resize(dims[0]);
  for (std::size_t i = 0; i < dims[0]; ++i) out.position[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

void write_initial_conditions(const std::string& path, const std::array<ParticleSet, kParticleTypes>& types,
                              const std::vector<double>& box, double time) {
  h5::silence_errors();
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  if (!file.valid()) throw InputError(path + ": cannot create the file");
  std::vector<std::uint64_t> counts(kParticleTypes, 0);
  for (int t = 0; t < kParticleTypes; ++t) counts[t] = types[t].size();
  {
    h5::Handle header(H5Gcreate2(file, "Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    h5::write_attribute(header, "NumPart_ThisFile", counts);
    h5::write_attribute(header, "NumPart_Total", counts);
    h5::write_attribute(header, "NumPart_Total_HighWord", std::vector<std::uint64_t>(kParticleTypes, 0));
    h5::write_attribute(header, "MassTable", std::vector<double>(kParticleTypes, 0.0));
    h5::write_attribute(header, "Time", time);
    h5::write_attribute(header, "Redshift", 0.0);
    if (box.size() == 1) h5::write_attribute(header, "BoxSize", box[0]);
    else h5::write_attribute(header, "BoxSize", box);
    h5::write_attribute(header, "NumFilesPerSnapshot", 1);
    h5::write_attribute(header, "Flag_Entropy_ICs", 0);
  }
  auto write = [](hid_t group, const std::string& name, const void* data, hsize_t rows, hsize_t columns, hid_t type) {
    hsize_t dims[2] = {rows, columns};
    h5::Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr));
    h5::Handle dataset(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!dataset.valid() || (rows > 0 && H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
      throw InputError("cannot write dataset " + name);
  };
  for (int t = 0; t < kParticleTypes; ++t) {
    const ParticleSet& p = types[t];
    if (p.size() == 0) continue;
    h5::Handle group(H5Gcreate2(file, group_name(t).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    write(group, "Coordinates", p.position.data(), p.size(), 3, H5T_NATIVE_DOUBLE);
    write(group, "Velocities", p.velocity.data(), p.size(), 3, H5T_NATIVE_DOUBLE);
    write(group, "Masses", p.mass.data(), p.size(), 1, H5T_NATIVE_DOUBLE);
    write(group, "ParticleIDs", p.id.data(), p.size(), 1, H5T_NATIVE_UINT64);
    if (!p.internal_energy.empty()) write(group, "InternalEnergy", p.internal_energy.data(), p.size(), 1, H5T_NATIVE_DOUBLE);
    if (!p.smoothing_length.empty())
      write(group, "SmoothingLength", p.smoothing_length.data(), p.size(), 1, H5T_NATIVE_DOUBLE);
    for (const auto& [name, values] : p.extra) write(group, name, values.data(), p.size(), 1, H5T_NATIVE_DOUBLE);
  }
}

}  // namespace virial
