// Snapshots written by 1, 2 or 3 ranks (one file, or one file per rank group) read back
// as the very arrays that were written; restart archives restore the store exactly.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/hdf5_util.hpp"
#include "test_support.hpp"
#include "virial/app/run_config.hpp"
#include "virial/domain/domain.hpp"
#include "virial/io/initial_conditions.hpp"
#include "virial/io/restart.hpp"
#include "virial/io/snapshot.hpp"

using namespace virial;
using namespace virial::testing;

namespace {
ParameterSet minimal_parameters() {
  static ParameterSchema schema = full_schema();
  return parse_parameter_text(
      "InitCondFile ic\nOutputDir out\nTimeBegin 0\nTimeMax 1\nBoxSize 1\nMaxSizeTimestep 0.1\n"
      "TimeBetSnapshot 0.5\nPhysics\n",
      "test.param", schema);
}
}  // namespace

TEST(Snapshot, WriteThenReadReturnsIdenticalArrays) {
  Communicator comm;
  const std::string dir = scratch_dir(comm, "snap");
  ParticleStore store;
  fill_cloud(comm, store, 12345);
  Domain(comm, Box{{1, 1, 1}, true, 3}).decompose(store);
  ParameterSet params = minimal_parameters();
  ASSERT_TRUE(params.problems().empty());
  for (int files : {1, std::min(2, comm.size()), comm.size()}) {
    SnapshotContent content;
    content.time = 0.25;
    content.box_size = {1.0};
    content.parameters = &params;
    std::string path = write_snapshot(comm, store, content, dir, "snapshot", files, files);
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    // Read it back with the IC reader, as a user continuing from a snapshot would.
    std::string name = files == 1 ? path : path + "/snapshot_" + std::string(files < 10 ? "00" : "0") +
                                               std::to_string(files);
    ParticleStore back;
    InitialConditionsInfo info = read_initial_conditions(name, comm, back, Box{{1, 1, 1}, true, 3});
    EXPECT_EQ(info.files.size(), static_cast<std::size_t>(files));
    EXPECT_DOUBLE_EQ(info.time, 0.25);
    EXPECT_EQ(comm.sum<unsigned long long>(back.size()), 12345u);
    auto ids = back.get<std::uint64_t>(back.core().id);
    auto pos = back.get<Vec3>(back.core().position);
    auto vel = back.get<Vec3>(back.core().velocity);
    auto mass = back.get<double>(back.core().mass);
    auto type = back.get<std::int32_t>(back.core().type);
    auto u = back.get<double>(back.core().internal_energy);
    for (std::size_t i = 0; i < back.size(); ++i) {
      ASSERT_EQ(pos[i].x, cloud_position(ids[i]).x);
      ASSERT_EQ(pos[i].y, cloud_position(ids[i]).y);
      ASSERT_EQ(vel[i].z, cloud_velocity(ids[i]).z);
      ASSERT_EQ(mass[i], cloud_mass(ids[i]));
      ASSERT_EQ(type[i], cloud_type(ids[i]));
      if (i < back.gas_count()) {
        ASSERT_EQ(u[i], cloud_energy(ids[i]));
      }
    }
  }
}

TEST(Snapshot, HeaderAndParametersFollowGadget4Layout) {
  Communicator comm;
  const std::string dir = scratch_dir(comm, "snaphdr");
  ParticleStore store;
  fill_cloud(comm, store, 500);
  ParameterSet params = minimal_parameters();
  SnapshotContent content;
  content.time = 0.5;
  content.box_size = {2.0, 0.25, 0.25};
  content.parameters = &params;
  std::string path = write_snapshot(comm, store, content, dir, "snap", 3, 1);
  EXPECT_EQ(path, dir + "/snap_003.hdf5");
  if (comm.is_root()) {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    h5::Handle header(H5Gopen2(file, "Header", H5P_DEFAULT));
    EXPECT_EQ(h5::read_attribute_doubles(header, "BoxSize"), (std::vector<double>{2.0, 0.25, 0.25}));
    EXPECT_EQ(h5::read_attribute_doubles(header, "Time").at(0), 0.5);
    for (const char* key : {"Redshift", "Omega0", "OmegaLambda", "HubbleParam", "NumPart_Total", "MassTable"})
      EXPECT_TRUE(h5::has_attribute(header, key)) << key;
    h5::Handle parameters(H5Gopen2(file, "Parameters", H5P_DEFAULT));
    EXPECT_EQ(h5::read_attribute_doubles(parameters, "MaxSizeTimestep").at(0), 0.1);
    EXPECT_EQ(h5::read_attribute_string(parameters, "OutputDir"), "out");
    // Numbers are stored as numbers, not text.
    h5::Handle attr(H5Aopen(parameters, "TimeBetSnapshot", H5P_DEFAULT));
    h5::Handle type(H5Aget_type(attr));
    EXPECT_EQ(H5Tget_class(type), H5T_FLOAT);
  }
}

TEST(Restart, ArchiveRestoresEveryRestartField) {
  Communicator comm;
  const std::string dir = scratch_dir(comm, "restart");
  ParticleStore store;
  fill_cloud(comm, store, 3000);
  FieldId extra = store.add_field({"ModuleScratch", FieldType::Float64, FieldScope::Gas, field_flags::state, "", ""});
  auto values = store.get<double>(extra);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.1 * static_cast<double>(i);
  RestartArchive archive;
  archive.put_value("answer", 42.5);
  archive.put_particles(store);
  archive.save(comm, dir);

  ParticleStore back;
  back.add_field(store.info(extra));
  RestartArchive loaded = RestartArchive::load(comm, dir);
  EXPECT_EQ(loaded.value<double>("answer"), 42.5);
  loaded.get_particles(back);
  ASSERT_EQ(back.size(), store.size());
  ASSERT_EQ(back.gas_count(), store.gas_count());
  for (FieldId f = 0; f < store.field_count(); ++f) {
    if (!(store.info(f).flags & field_flags::restart)) continue;
    const std::size_t bytes = store.length(f) * element_size(store.info(f).type);
    EXPECT_EQ(std::memcmp(store.raw(f), back.raw(f), bytes), 0) << store.info(f).name;
  }
  // A store that lacks a field the archive does not have is an error, not a silent zero.
  ParticleStore other;
  other.add_field({"NotSaved", FieldType::Float64, FieldScope::AllParticles, field_flags::state, "", ""});
  EXPECT_THROW(loaded.get_particles(other), std::exception);
}
