// IC reader: single and multi-file sets, float32/float64 and uint32/uint64, MassTable
// or Masses, read on any number of ranks; bad ICs give a clear InputError.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "io/hdf5_util.hpp"
#include "test_support.hpp"
#include "virial/core/errors.hpp"
#include "virial/io/initial_conditions.hpp"

using namespace virial;
using namespace virial::testing;

namespace {

struct IcLayout {
  int files = 1;
  bool single_precision = false;
  bool ids_32bit = false;
  bool mass_table_for_type1 = false;  // type 1 masses from MassTable, no dataset
};

// The IDs of the test ICs: gas 1..n_gas, type-1 particles after them.
constexpr std::uint64_t kGas = 1000, kDark = 700;
double type1_mass() { return 0.25; }

// Writes the test cloud's first kGas gas and kDark type-1 particles, split over files.
// `tamper` may change a file after it is written (to make bad ICs).
void write_ics(const std::string& base, const IcLayout& layout,
               const std::function<void(hid_t file, int index)>& tamper = {}) {
  std::vector<std::uint64_t> gas_ids, dark_ids;
  for (std::uint64_t id = 1; gas_ids.size() < kGas || dark_ids.size() < kDark; ++id) {
    if (cloud_type(id) == 0 && gas_ids.size() < kGas) gas_ids.push_back(id);
    if (cloud_type(id) == 1 && dark_ids.size() < kDark) dark_ids.push_back(id);
  }
  const std::vector<std::uint64_t>* lists[2] = {&gas_ids, &dark_ids};
  const hid_t float_type = layout.single_precision ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
  const hid_t id_type = layout.ids_32bit ? H5T_NATIVE_UINT32 : H5T_NATIVE_UINT64;
  for (int f = 0; f < layout.files; ++f) {
    std::string path = layout.files == 1 ? base + ".hdf5" : base + "." + std::to_string(f) + ".hdf5";
    h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<std::uint64_t> this_file(6, 0), total(6, 0);
    std::vector<std::uint64_t> begin(2), end(2);
    for (int t = 0; t < 2; ++t) {
      std::uint64_t n = lists[t]->size();
      begin[t] = n * f / layout.files;
      end[t] = n * (f + 1) / layout.files;
      this_file[t] = end[t] - begin[t];
      total[t] = n;
    }
    std::vector<double> mass_table(6, 0.0);
    if (layout.mass_table_for_type1) mass_table[1] = type1_mass();
    {
      h5::Handle header(H5Gcreate2(file, "Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      h5::write_attribute(header, "NumPart_ThisFile", this_file);
      h5::write_attribute(header, "NumPart_Total", total);
      h5::write_attribute(header, "MassTable", mass_table);
      h5::write_attribute(header, "Time", 0.0);
      h5::write_attribute(header, "BoxSize", 1.0);
      h5::write_attribute(header, "NumFilesPerSnapshot", layout.files);
    }
    for (int t = 0; t < 2; ++t) {
      h5::Handle group(H5Gcreate2(file, ("PartType" + std::to_string(t)).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      const std::size_t n = this_file[t];
      std::vector<double> pos, vel, mass, u;
      std::vector<std::uint64_t> ids;
      for (std::size_t k = begin[t]; k < end[t]; ++k) {
        std::uint64_t id = (*lists[t])[k];
        Vec3 p = cloud_position(id), v = cloud_velocity(id);
        pos.insert(pos.end(), {p.x, p.y, p.z});
        vel.insert(vel.end(), {v.x, v.y, v.z});
        mass.push_back(t == 1 && layout.mass_table_for_type1 ? type1_mass() : cloud_mass(id));
        u.push_back(cloud_energy(id));
        ids.push_back(id);
      }
      auto write = [&](const char* name, const void* data, hid_t file_type, hid_t memory_type, int columns) {
        hsize_t dims[2] = {n, static_cast<hsize_t>(columns)};
        h5::Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr));
        h5::Handle ds(H5Dcreate2(group, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        if (n) H5Dwrite(ds, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
      };
      write("Coordinates", pos.data(), float_type, H5T_NATIVE_DOUBLE, 3);
      write("Velocities", vel.data(), float_type, H5T_NATIVE_DOUBLE, 3);
      write("ParticleIDs", ids.data(), id_type, H5T_NATIVE_UINT64, 1);
      if (!(t == 1 && layout.mass_table_for_type1)) write("Masses", mass.data(), float_type, H5T_NATIVE_DOUBLE, 1);
      if (t == 0) write("InternalEnergy", u.data(), float_type, H5T_NATIVE_DOUBLE, 1);
    }
    if (tamper) tamper(file, f);
  }
}

double as_stored(double x, bool single) { return single ? static_cast<double>(static_cast<float>(x)) : x; }

}  // namespace

TEST(InitialConditions, EveryLayoutReadsBackExactly) {
  Communicator comm;
  const std::string dir = scratch_dir(comm, "ics");
  std::vector<IcLayout> layouts = {{1, false, false, false}, {1, true, true, false}, {3, false, true, true},
                                   {2, true, false, true}};
  int n = 0;
  for (const IcLayout& layout : layouts) {
    const std::string base = dir + "/ic" + std::to_string(n++);
    if (comm.is_root()) write_ics(base, layout);
    comm.barrier();
    ParticleStore store;
    InitialConditionsInfo info = read_initial_conditions(base, comm, store, Box{{1, 1, 1}, true, 3});
    EXPECT_EQ(info.files.size(), static_cast<std::size_t>(layout.files));
    EXPECT_EQ(info.total[0], kGas);
    EXPECT_EQ(info.total[1], kDark);
    EXPECT_EQ(comm.sum<unsigned long long>(store.size()), kGas + kDark);
    EXPECT_EQ(comm.sum<unsigned long long>(store.gas_count()), kGas);
    auto ids = store.get<std::uint64_t>(store.core().id);
    auto pos = store.get<Vec3>(store.core().position);
    auto vel = store.get<Vec3>(store.core().velocity);
    auto mass = store.get<double>(store.core().mass);
    auto type = store.get<std::int32_t>(store.core().type);
    auto u = store.get<double>(store.core().internal_energy);
    const bool sp = layout.single_precision;
    for (std::size_t i = 0; i < store.size(); ++i) {
      const std::uint64_t id = ids[i];
      ASSERT_EQ(type[i], i < store.gas_count() ? 0 : 1);
      ASSERT_EQ(type[i], cloud_type(id));
      // A float32 coordinate may round up to exactly 1.0, which the periodic wrap maps to 0.
      ASSERT_EQ(pos[i].x, Box({{1, 1, 1}, true, 3}).wrap({as_stored(cloud_position(id).x, sp), 0, 0}).x);
      ASSERT_EQ(vel[i].z, as_stored(cloud_velocity(id).z, sp));
      double want_mass = type[i] == 1 && layout.mass_table_for_type1 ? type1_mass() : as_stored(cloud_mass(id), sp);
      ASSERT_EQ(mass[i], want_mass);
      if (i < store.gas_count()) {
        ASSERT_EQ(u[i], as_stored(cloud_energy(id), sp));
      }
    }
  }
}

namespace {

// Writes a bad IC set and expects read_initial_conditions to fail on every rank with a
// message containing `expected`.
void expect_bad_ics(const Communicator& comm, const std::string& dir, const std::string& name,
                    const std::function<void(hid_t, int)>& tamper, const std::string& expected) {
  const std::string base = dir + "/" + name;
  if (comm.is_root()) write_ics(base, IcLayout{}, tamper);
  comm.barrier();
  ParticleStore store;
  std::string message;
  try {
    read_initial_conditions(base, comm, store, Box{{1, 1, 1}, true, 3});
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find(expected), std::string::npos) << name << ": got '" << message << "'";
  // Every rank saw the same message.
  EXPECT_EQ(comm.broadcast(message), message);
}

void overwrite_first(hid_t file, const char* dataset, double value) {
  h5::Handle ds(H5Dopen2(file, dataset, H5P_DEFAULT));
  h5::Handle space(H5Dget_space(ds));
  hsize_t start[2] = {0, 0}, count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  h5::Handle memory(H5Screate_simple(1, count, nullptr));
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, &value);
}

}  // namespace

TEST(InitialConditions, BadFilesGiveClearErrors) {
  Communicator comm;
  const std::string dir = scratch_dir(comm, "badics");
  expect_bad_ics(comm, dir, "missing_group", [](hid_t f, int) { H5Ldelete(f, "PartType1", H5P_DEFAULT); },
                 "the group /PartType1 is missing");
  expect_bad_ics(comm, dir, "missing_dataset",
                 [](hid_t f, int) { H5Ldelete(f, "PartType0/InternalEnergy", H5P_DEFAULT); },
                 "/PartType0/InternalEnergy is missing");
  expect_bad_ics(comm, dir, "count_mismatch",
                 [](hid_t f, int) {
                   h5::Handle header(H5Gopen2(f, "Header", H5P_DEFAULT));
                   std::vector<std::uint64_t> n = {kGas + 5, kDark, 0, 0, 0, 0};
                   h5::write_attribute(header, "NumPart_ThisFile", n);
                   h5::write_attribute(header, "NumPart_Total", n);
                 },
                 "rows but NumPart_ThisFile[0] = 1005");
  expect_bad_ics(comm, dir, "nan_position", [](hid_t f, int) { overwrite_first(f, "PartType1/Coordinates", NAN); },
                 "non-finite position");
  expect_bad_ics(comm, dir, "negative_mass", [](hid_t f, int) { overwrite_first(f, "PartType0/Masses", -1.0); },
                 "mass -1");
  expect_bad_ics(comm, dir, "duplicate_id",
                 [](hid_t f, int) {
                   // The first type-1 particle gets the ID of the first gas particle.
                   std::uint64_t first_gas = 0;
                   {
                     h5::Handle gas(H5Dopen2(f, "PartType0/ParticleIDs", H5P_DEFAULT));
                     std::vector<std::uint64_t> all(kGas);
                     H5Dread(gas, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data());
                     first_gas = all[0];
                   }
                   h5::Handle ds(H5Dopen2(f, "PartType1/ParticleIDs", H5P_DEFAULT));
                   h5::Handle space(H5Dget_space(ds));
                   hsize_t start = 0, count = 1;
                   H5Sselect_hyperslab(space, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
                   h5::Handle memory(H5Screate_simple(1, &count, nullptr));
                   H5Dwrite(ds, H5T_NATIVE_UINT64, memory, space, H5P_DEFAULT, &first_gas);
                 },
                 "occurs more than once");
  expect_bad_ics(comm, dir, "no_particles",
                 [](hid_t f, int) {
                   h5::Handle header(H5Gopen2(f, "Header", H5P_DEFAULT));
                   std::vector<std::uint64_t> none(6, 0);
                   h5::write_attribute(header, "NumPart_ThisFile", none);
                   h5::write_attribute(header, "NumPart_Total", none);
                 },
                 "contain no particles");
  // Not HDF5 at all, and a file cut short.
  if (comm.is_root()) {
    std::ofstream(dir + "/text.hdf5") << "InitCondFile is not this\n";
    write_ics(dir + "/cut", IcLayout{});
    std::filesystem::resize_file(dir + "/cut.hdf5", 1500);
  }
  comm.barrier();
  for (auto [name, expected] : {std::pair{"text", "not an HDF5 file"}, std::pair{"cut", "cut"},
                                std::pair{"does_not_exist", "neither"}}) {
    ParticleStore store;
    std::string message;
    try {
      read_initial_conditions(dir + "/" + name, comm, store, Box{{1, 1, 1}, true, 3});
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(expected), std::string::npos) << name << ": got '" << message << "'";
  }
}
