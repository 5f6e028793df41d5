// Parameter schema and parser: a GADGET-4 file parses to exact values; every kind of
// problem is reported with file and line, all at once; ignored keys are listed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "virial/core/errors.hpp"
#include "virial/core/parameters.hpp"

namespace virial {
namespace {

ParameterSchema core_schema() {
  ParameterSchema schema;
  declare_core_parameters(schema);
  return schema;
}

// The keys every run needs; tests append what they exercise.
const std::string kRequired =
    "InitCondFile  ics/sod\n"
    "OutputDir     out\n"
    "TimeBegin     0\n"
    "TimeMax       1\n"
    "BoxSize       1\n"
    "MaxSizeTimestep 0.01\n";

// All problems, one per line: comparing it with one expected line also checks that there
// is no other problem.
std::string problems_text(const ParameterSet& set) {
  std::string text;
  for (const std::string& problem : set.problems()) text += (text.empty() ? "" : "\n") + problem;
  return text;
}

TEST(Parameters, Gadget4StyleFileParsesToExactValues) {
  const ParameterSchema schema = core_schema();
  const std::string text =
      "% GADGET-4 style parameter file\n"
      "\n"
      "InitCondFile        ./ics/box      % comment after a value\n"
      "OutputDir           ./output\n"
      "SnapshotFileBase    snap\n"
      "ICFormat            3\n"
      "SnapFormat          3\n"
      "\t\n"
      "TimeBegin           0.0\n"
      "TimeMax             2.5e0\n"
      "ComovingIntegrationOn 0\n"
      "BoxSize             100.\n"
      "Omega0              0.3\n"
      "OmegaLambda         .7\n"
      "HubbleParam         0.7\n"
      "OutputListOn        0\n"
      "TimeBetSnapshot     1E-1\n"
      "TimeOfFirstSnapshot 0\n"
      "NumFilesPerSnapshot 1e0\n"
      "MaxSizeTimestep     0x1p-7\n"           // a C hex float: 1/128
      "ErrTolIntAccuracy   2.5e-2\n"
      "TypeOfOpeningCriterion 1\n"
      "ErrTolTheta         0.7\n"
      "ErrTolForceAcc      +0.0025\n"
      "DesNumNgb           64\n"
      "MaxNumNgbDeviation  2\n"
      "UnitLength_in_cm    3.085678e24\r\n"    // a file edited on Windows
      "UnitMass_in_g       1.989e43\n"
      "UnitVelocity_in_cm_per_s 1e5\n"
      "GravityConstantInternal 0\n"
      "SofteningComovingClass0 0.05\n"
      "SofteningMaxPhysClass0  0.025\n"
      "SofteningClassOfPartType1 0\n"
      "MaxMemSize          1800\n"
      "# a GADGET-4 comment line\n"
      "TopNodeFactor       2.5   # and a trailing one\n";
  ParameterSet set = parse_parameter_text(text, "box.param", schema);
  EXPECT_EQ(problems_text(set), "");
  EXPECT_NO_THROW(set.raise_if_problems());

  EXPECT_EQ(set.file(), "box.param");
  EXPECT_EQ(set.text("InitCondFile"), "./ics/box");
  EXPECT_EQ(set.text("OutputDir"), "./output");
  EXPECT_EQ(set.text("SnapshotFileBase"), "snap");
  EXPECT_EQ(set.integer("ICFormat"), 3);
  EXPECT_DOUBLE_EQ(set.real("TimeBegin"), 0.0);
  EXPECT_DOUBLE_EQ(set.real("TimeMax"), 2.5);
  EXPECT_DOUBLE_EQ(set.real("BoxSize"), 100.0);
  EXPECT_EQ(set.reals("BoxSize"), std::vector<double>{100.0});
  EXPECT_DOUBLE_EQ(set.real("OmegaLambda"), 0.7);
  EXPECT_DOUBLE_EQ(set.real("TimeBetSnapshot"), 0.1);
  EXPECT_EQ(set.integer("NumFilesPerSnapshot"), 1);
  EXPECT_EQ(set.real("MaxSizeTimestep"), 1.0 / 128.0);
  EXPECT_DOUBLE_EQ(set.real("ErrTolForceAcc"), 0.0025);
  EXPECT_DOUBLE_EQ(set.real("DesNumNgb"), 64.0);
  EXPECT_DOUBLE_EQ(set.real("UnitLength_in_cm"), 3.085678e24);
  EXPECT_DOUBLE_EQ(set.real("SofteningComovingClass0"), 0.05);
  EXPECT_DOUBLE_EQ(set.real("SofteningMaxPhysClass0"), 0.025);
  EXPECT_EQ(set.integer("SofteningClassOfPartType1"), 0);

  // Values come from the file or the schema's defaults.
  EXPECT_TRUE(set.given("BoxSize"));
  EXPECT_FALSE(set.given("CourantFac"));
  EXPECT_TRUE(set.has("CourantFac"));
  EXPECT_DOUBLE_EQ(set.real("CourantFac"), 0.15);
  EXPECT_DOUBLE_EQ(set.real("AdiabaticIndex"), 5.0 / 3.0);
  EXPECT_EQ(set.text("SphKernel"), "cubic");
  EXPECT_EQ(set.integer("NumDimensions"), 3);
  EXPECT_EQ(set.words("Physics"), (std::vector<std::string>{"gravity", "hydro"}));
  EXPECT_EQ(set.active_components(), (std::set<std::string>{"core", "gravity", "hydro"}));

  // Optional keys whose default is derived in code have no value of their own.
  EXPECT_FALSE(set.has("PeriodicBoundariesOn"));
  EXPECT_FALSE(set.has("TimeBetStatistics"));
  EXPECT_DOUBLE_EQ(set.real_or("TimeBetStatistics", 0.01), 0.01);
  EXPECT_EQ(set.integer_or("PeriodicBoundariesOn", 1), 1);
  EXPECT_EQ(set.integer_or("NumDimensions", 1), 3);
  EXPECT_THROW(set.real("TimeBetStatistics"), ConfigError);

  EXPECT_EQ(set.ignored_keys(), (std::vector<std::string>{"MaxMemSize", "TopNodeFactor"}));
}

TEST(Parameters, Gadget4OutputListFileWithSemicolonComments) {
  const ParameterSchema schema = core_schema();
  // As in GADGET-4's examples/DM-L50-N128/param.txt.
  const std::string text =
      "InitCondFile         ./dummy.dat       % we will here create the ICs upon startup\n"
      "OutputDir            ./output\n"
      "OutputListFilename   outputs.txt\n"
      "ICFormat             3\n"
      "TimeBegin            0.015625   % Begin of the simulation, z = 63\n"
      "TimeMax\t             1.0\n"
      "ComovingIntegrationOn 1 \n"
      "Omega0\t               0.308\n"
      "Hubble               100.0\n"
      "BoxSize              50.0\n"
      "OutputListOn         1 \n"
      "TimeBetSnapshot      0.0\n"
      "MaxSizeTimestep      0.005\n"
      "UnitLength_in_cm     3.085678e24        ;  Mpc / h\n"
      "SofteningComovingClass0  0.01           ; 10 kpc/h\n"
      "NSample              128\n"
      "Seed                 181170\n";
  ParameterSet set = parse_parameter_text(text, "dm.param", schema);
  ASSERT_EQ(problems_text(set), "");
  EXPECT_EQ(set.text("InitCondFile"), "./dummy.dat");
  EXPECT_DOUBLE_EQ(set.real("TimeMax"), 1.0);
  EXPECT_EQ(set.integer("ComovingIntegrationOn"), 1);
  EXPECT_DOUBLE_EQ(set.real("Omega0"), 0.308);
  EXPECT_DOUBLE_EQ(set.real("TimeBetSnapshot"), 0.0);  // the caller accepts 0 with a list
  EXPECT_DOUBLE_EQ(set.real("UnitLength_in_cm"), 3.085678e24);
  EXPECT_DOUBLE_EQ(set.real("SofteningComovingClass0"), 0.01);
  EXPECT_EQ(set.ignored_keys(), (std::vector<std::string>{"NSample", "Seed"}));
}

TEST(Parameters, NumbersInAnyCNotation) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired +
                                              "TimeBetSnapshot 1.e-3\n"
                                              "ErrTolIntAccuracy 25E-3\n"
                                              "NumFilesPerSnapshot 1e3\n"
                                              "PMGrid 64.0\n"
                                              "CpuTimeBetRestartFile 7200.\n"
                                              "OmegaLambda -0.5\n",
                                          "n.param", schema);
  ASSERT_EQ(problems_text(set), "");
  EXPECT_DOUBLE_EQ(set.real("TimeBetSnapshot"), 0.001);
  EXPECT_DOUBLE_EQ(set.real("ErrTolIntAccuracy"), 0.025);
  EXPECT_EQ(set.integer("NumFilesPerSnapshot"), 1000);
  EXPECT_EQ(set.integer("PMGrid"), 64);
  EXPECT_DOUBLE_EQ(set.real("CpuTimeBetRestartFile"), 7200.0);
  EXPECT_DOUBLE_EQ(set.real("OmegaLambda"), -0.5);
  EXPECT_DOUBLE_EQ(set.real("NumFilesPerSnapshot"), 1000.0);  // an integer reads as a real
}

TEST(Parameters, ElongatedBoxHasThreeLengths) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(
      "InitCondFile a\nOutputDir b\nTimeBegin 0\nTimeMax 1\nBoxSize 4 1 1\nMaxSizeTimestep 1\n",
      "tube.param", schema);
  ASSERT_EQ(problems_text(set), "");
  EXPECT_EQ(set.reals("BoxSize"), (std::vector<double>{4.0, 1.0, 1.0}));
  EXPECT_THROW(set.real("BoxSize"), std::logic_error);  // three values: use reals()
}

TEST(Parameters, UnknownKeySuggestsTheClosestKey) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetSnapshot 0.1\nErrTolThetta 0.5\n",
                                          "run.param", schema);
  EXPECT_EQ(problems_text(set),
            "run.param:8: unknown key 'ErrTolThetta' (did you mean 'ErrTolTheta'?)");

  set = parse_parameter_text(kRequired + "timebetsnapshot 0.1\n", "run.param", schema);
  ASSERT_EQ(set.problems().size(), 1u);
  EXPECT_NE(set.problems()[0].find("run.param:7: unknown key 'timebetsnapshot'"),
            std::string::npos);
  EXPECT_NE(set.problems()[0].find("did you mean 'TimeBetSnapshot'?"), std::string::npos);
  EXPECT_NE(set.problems()[0].find("case-sensitive"), std::string::npos);

  // A misspelt family member is matched with its own number.
  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nSofteningComovingClas3 0.1\n",
                             "run.param", schema);
  EXPECT_NE(problems_text(set).find("did you mean 'SofteningComovingClass3'?"),
            std::string::npos);

  // Nothing close: no suggestion.
  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nQwertyuiopZxcv 1\n", "run.param",
                             schema);
  EXPECT_EQ(problems_text(set), "run.param:8: unknown key 'QwertyuiopZxcv'");
}

TEST(Parameters, ClosestRanksByEditDistance) {
  const ParameterSchema schema = core_schema();
  EXPECT_EQ(schema.closest("BoxSiz"), std::vector<std::string>{"BoxSize"});
  EXPECT_EQ(schema.closest("OMEGA0"), std::vector<std::string>{"Omega0"});
  EXPECT_EQ(schema.closest("SofteningClassOfPartType"),
            std::vector<std::string>{"SofteningClassOfPartType0"});
  std::vector<std::string> three = schema.closest("TimeBetSnapshots", 3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_EQ(three[0], "TimeBetSnapshot");
}

TEST(Parameters, DuplicateKeyNamesBothLines) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetSnapshot 0.1\nBoxSize 2\n",
                                          "dup.param", schema);
  EXPECT_EQ(problems_text(set), "dup.param:8: duplicate key 'BoxSize' (first given on line 5)");
  EXPECT_DOUBLE_EQ(set.real("BoxSize"), 1.0);  // the first one counts

  // Ignored keys and keys of inactive components count too.
  set = parse_parameter_text(kRequired +
                                 "TimeBetSnapshot 0.1\nPhysics gravity\n"
                                 "MaxMemSize 1\nMaxMemSize 2\nDesNumNgb 1\nDesNumNgb 2\n",
                             "dup.param", schema);
  ASSERT_EQ(set.problems().size(), 2u);
  EXPECT_EQ(set.problems()[0], "dup.param:10: duplicate key 'MaxMemSize' (first given on line 9)");
  EXPECT_EQ(set.problems()[1], "dup.param:12: duplicate key 'DesNumNgb' (first given on line 11)");
  EXPECT_EQ(set.ignored_keys(), (std::vector<std::string>{"MaxMemSize", "DesNumNgb"}));
}

TEST(Parameters, MissingRequiredKey) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(
      "InitCondFile ics\nTimeBegin 0\nTimeMax 1\nBoxSize 1\nMaxSizeTimestep 0.1\n", "m.param",
      schema);
  ASSERT_EQ(set.problems().size(), 1u);
  const std::string& problem = set.problems().front();
  EXPECT_EQ(problem.rfind("m.param: missing required key 'OutputDir' (", 0), 0u) << problem;
  EXPECT_NE(problem.find("directory"), std::string::npos);  // the key's doc line
}

TEST(Parameters, WrongType) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetSnapshot abc\n", "t.param", schema);
  EXPECT_EQ(problems_text(set), "t.param:7: TimeBetSnapshot: 'abc' is not a number");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nNumFilesPerSnapshot 2.5\n",
                             "t.param", schema);
  EXPECT_EQ(problems_text(set), "t.param:8: NumFilesPerSnapshot: '2.5' is not an integer");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1,5\n", "t.param", schema);
  EXPECT_EQ(problems_text(set), "t.param:7: TimeBetSnapshot: '1,5' is not a number");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot inf\n", "t.param", schema);
  EXPECT_EQ(problems_text(set), "t.param:7: TimeBetSnapshot: 'inf' is not a finite number");

  // A value that fails its check has no value: no default stands in for it.
  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nCourantFac fast\n", "t.param",
                             schema);
  EXPECT_EQ(set.problems().size(), 1u);
  EXPECT_FALSE(set.has("CourantFac"));
  try {
    set.real("CourantFac");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    std::string message = error.what();
    EXPECT_NE(message.find("'fast' is not a number"), std::string::npos) << message;
    EXPECT_NE(message.find("no value for 'CourantFac'"), std::string::npos) << message;
  }
}

TEST(Parameters, OutOfRangeStatesTheRange) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetStatistics 0\n", "r.param", schema);
  EXPECT_EQ(problems_text(set), "r.param:7: TimeBetStatistics: 0 is out of range: must be > 0");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nNumDimensions 4\n", "r.param",
                             schema);
  EXPECT_EQ(problems_text(set), "r.param:8: NumDimensions: 4 is out of range: must be in [1, 3]");

  set = parse_parameter_text(
      "InitCondFile a\nOutputDir b\nTimeBegin 0\nTimeMax 1\nBoxSize 1 -1 1\n"
      "MaxSizeTimestep 1\nTimeBetSnapshot 1\n",
      "r.param", schema);
  EXPECT_EQ(problems_text(set), "r.param:5: BoxSize: -1 is out of range: must be >= 0");
}

TEST(Parameters, NotOneOfTheChoices) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nSphKernel cubik\n",
                                          "c.param", schema);
  EXPECT_EQ(problems_text(set),
            "c.param:8: SphKernel: 'cubik' is not one of: cubic, quintic, wendland2, wendland4, "
            "wendland6");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nPhysics gravity hydrodynamics\n",
                             "c.param", schema);
  EXPECT_EQ(problems_text(set),
            "c.param:8: Physics: 'hydrodynamics' is not one of: gravity, hydro, conduction, "
            "viscosity, radiation, mhd, mixing");
}

TEST(Parameters, WrongNumberOfItems) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(
      "InitCondFile a\nOutputDir b\nTimeBegin 0\nTimeMax 1\nBoxSize 1 2 3 4\n"
      "MaxSizeTimestep 1\nTimeBetSnapshot 1\n",
      "i.param", schema);
  EXPECT_EQ(problems_text(set), "i.param:5: BoxSize: expects 1 to 3 numbers, got 4");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1 2\n", "i.param", schema);
  EXPECT_EQ(problems_text(set),
            "i.param:7: TimeBetSnapshot: expects one number, got 2 items '1 2' (a comment "
            "starts with %)");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot\n", "i.param", schema);
  EXPECT_EQ(problems_text(set), "i.param:7: TimeBetSnapshot: needs a value (number)");

  set = parse_parameter_text(kRequired + "TimeBetSnapshot = 1\n", "i.param", schema);
  EXPECT_EQ(problems_text(set), "i.param:7: TimeBetSnapshot: write 'Key Value' without '='");
}

TEST(Parameters, AllProblemsAreReportedAtOnce) {
  const ParameterSchema schema = core_schema();
  const std::string text =
      "InitCondFile ics\n"
      "TimeBegin 0\n"
      "TimeMax 1\n"
      "BoxSize -5\n"          // out of range
      "MaxSizeTimestep 0.1\n"
      "TimeBetSnapshot 0.1\n"
      "BoxSiz 3\n";           // unknown; and OutputDir is missing
  ParameterSet set = parse_parameter_text(text, "three.param", schema);
  ASSERT_EQ(set.problems().size(), 3u);
  try {
    set.raise_if_problems();
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "three.param: 3 problem(s) in the parameter file:\n"
              "three.param:4: BoxSize: -5 is out of range: must be >= 0\n"
              "three.param:7: unknown key 'BoxSiz' (did you mean 'BoxSize'?)\n"
              "three.param: missing required key 'OutputDir' (" +
                  schema.find("OutputDir")->doc + ")");
  }
}

TEST(Parameters, CallerChecksJoinTheReport) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "OutputListOn 1\n", "x.param", schema);
  ASSERT_EQ(problems_text(set), "");
  set.report_at("OutputListOn", "OutputListOn is 1 but OutputListFilename is not given");
  set.report_at("TimeBetSnapshot", "TimeBetSnapshot is needed");
  set.report("x.param: something else");
  ASSERT_EQ(set.problems().size(), 3u);
  EXPECT_EQ(set.problems()[0], "x.param:7: OutputListOn is 1 but OutputListFilename is not given");
  EXPECT_EQ(set.problems()[1], "x.param: TimeBetSnapshot is needed");
  EXPECT_THROW(set.raise_if_problems(), ConfigError);
}

TEST(Parameters, GadgetKeysAreIgnoredAndListed) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired +
                                              "TimeBetSnapshot 0.1\n"
                                              "MaxFilesWithConcurrentIO 8\n"
                                              "ErrTolThetaMax not-even-a-number\n"
                                              "SofteningHalo 0.1\n",
                                          "g.param", schema);
  EXPECT_EQ(problems_text(set), "");
  EXPECT_EQ(set.ignored_keys(), (std::vector<std::string>{"MaxFilesWithConcurrentIO",
                                                          "ErrTolThetaMax", "SofteningHalo"}));
  EXPECT_TRUE(schema.is_ignored("MaxMemSize"));
  EXPECT_FALSE(schema.is_ignored("BoxSize"));
  EXPECT_FALSE(schema.ignored().at("TopNodeFactor").empty());
  EXPECT_FALSE(set.has("MaxFilesWithConcurrentIO"));
}

TEST(Parameters, KeysOfInactiveComponentsAreNotChecked) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired +
                                              "TimeBetSnapshot 0.1\n"
                                              "Physics gravity\n"
                                              "DesNumNgb -3\n"
                                              "SphKernel nonsense\n"
                                              "ErrTolTheta 0.4\n",
                                          "grav.param", schema);
  EXPECT_EQ(problems_text(set), "");
  EXPECT_EQ(set.active_components(), (std::set<std::string>{"core", "gravity"}));
  EXPECT_TRUE(set.active("gravity"));
  EXPECT_FALSE(set.active("hydro"));
  EXPECT_EQ(set.ignored_keys(), (std::vector<std::string>{"DesNumNgb", "SphKernel"}));
  EXPECT_FALSE(set.has("DesNumNgb"));
  EXPECT_FALSE(set.has("CourantFac"));  // no defaults for an inactive component
  EXPECT_DOUBLE_EQ(set.real("ErrTolTheta"), 0.4);
  try {
    set.real("CourantFac");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("'hydro'"), std::string::npos) << error.what();
  }
  EXPECT_THROW(set.real("NoSuchKey"), std::logic_error);  // a code error, not the user's
}

TEST(Parameters, FamilyKeys) {
  const ParameterSchema schema = core_schema();
  ASSERT_NE(schema.find("SofteningComovingClass3"), nullptr);
  EXPECT_EQ(schema.find("SofteningComovingClass12")->name, "SofteningComovingClass#");
  EXPECT_EQ(schema.find("SofteningComovingClass"), nullptr);
  EXPECT_EQ(schema.find("SofteningComovingClass#"), nullptr);
  EXPECT_EQ(schema.find("SofteningComovingClass3a"), nullptr);

  ParameterSet set = parse_parameter_text(kRequired +
                                              "TimeBetSnapshot 0.1\n"
                                              "SofteningComovingClass3 0.02\n"
                                              "SofteningClassOfPartType4 3\n",
                                          "f.param", schema);
  ASSERT_EQ(problems_text(set), "");
  EXPECT_DOUBLE_EQ(set.real("SofteningComovingClass3"), 0.02);
  EXPECT_TRUE(set.given("SofteningComovingClass3"));
  EXPECT_FALSE(set.has("SofteningComovingClass0"));  // no default: required by the caller
  EXPECT_EQ(set.integer("SofteningClassOfPartType4"), 3);
  EXPECT_EQ(set.integer("SofteningClassOfPartType1"), 0);  // the family's default
  EXPECT_TRUE(set.has("SofteningClassOfPartType5"));
  EXPECT_FALSE(set.given("SofteningClassOfPartType5"));

  set = parse_parameter_text(kRequired + "TimeBetSnapshot 1\nSofteningComovingClass1 -1\n",
                             "f.param", schema);
  EXPECT_EQ(problems_text(set),
            "f.param:8: SofteningComovingClass1: -1 is out of range: must be >= 0");
}

TEST(Parameters, EmptyPhysicsMeansNoEffects) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired +
                                              "TimeBetSnapshot 0.1\n"
                                              "Physics     % free streaming\n"
                                              "ErrTolTheta -1\n",
                                          "free.param", schema);
  ASSERT_EQ(problems_text(set), "");
  EXPECT_TRUE(set.given("Physics"));
  EXPECT_TRUE(set.words("Physics").empty());
  EXPECT_EQ(set.active_components(), std::set<std::string>{"core"});
  EXPECT_EQ(set.ignored_keys(), std::vector<std::string>{"ErrTolTheta"});
}

TEST(Parameters, EntriesHoldFileValuesAndDefaultsSortedByName) {
  const ParameterSchema schema = core_schema();
  ParameterSet set = parse_parameter_text(kRequired + "TimeBetSnapshot 0.1\nCourantFac 0.2\n",
                                          "e.param", schema);
  ASSERT_EQ(problems_text(set), "");
  std::vector<ParameterEntry> entries = set.entries();
  ASSERT_FALSE(entries.empty());
  EXPECT_TRUE(std::is_sorted(entries.begin(), entries.end(),
                             [](const auto& a, const auto& b) { return a.name < b.name; }));
  auto entry = [&](const std::string& name) -> const ParameterEntry* {
    for (const auto& e : entries)
      if (e.name == name) return &e;
    return nullptr;
  };
  ASSERT_NE(entry("BoxSize"), nullptr);
  EXPECT_EQ(entry("BoxSize")->value, "1");
  EXPECT_TRUE(entry("BoxSize")->from_file);
  EXPECT_EQ(entry("BoxSize")->line, 5);
  EXPECT_EQ(entry("BoxSize")->type, KeyType::Reals);
  ASSERT_NE(entry("CourantFac"), nullptr);
  EXPECT_EQ(entry("CourantFac")->value, "0.2");
  ASSERT_NE(entry("UnitMass_in_g"), nullptr);
  EXPECT_EQ(entry("UnitMass_in_g")->value, "1.989e43");
  EXPECT_FALSE(entry("UnitMass_in_g")->from_file);
  EXPECT_EQ(entry("UnitMass_in_g")->line, 0);
  ASSERT_NE(entry("Physics"), nullptr);
  EXPECT_EQ(entry("Physics")->value, "gravity hydro");
  // A family's default names no real key, so it is not an entry.
  EXPECT_EQ(entry("SofteningClassOfPartType#"), nullptr);
}

TEST(Parameters, MarkdownMentionsEveryKey) {
  const ParameterSchema schema = core_schema();
  const std::string doc = schema.markdown();
  for (const KeySpec& spec : schema.keys())
    EXPECT_NE(doc.find("`" + spec.name + "`"), std::string::npos) << spec.name;
  for (const auto& [name, why] : schema.ignored()) {
    EXPECT_NE(doc.find("`" + name + "`"), std::string::npos) << name;
    EXPECT_NE(doc.find(why), std::string::npos) << name;
  }
  EXPECT_NE(doc.find("| key | type | default | range / choices | unit | meaning |"),
            std::string::npos);
  EXPECT_LT(doc.find("## core"), doc.find("## gravity"));
  EXPECT_LT(doc.find("## gravity"), doc.find("## hydro"));
  EXPECT_NE(doc.find("| `NumDimensions` | integer | `3` | [1, 3] |"), std::string::npos);
  EXPECT_NE(doc.find("| `InitCondFile` | text | **required** |"), std::string::npos);
}

KeySpec real_key(std::string name, std::optional<std::string> default_value) {
  KeySpec spec;
  spec.name = std::move(name);
  spec.type = KeyType::Real;
  spec.default_value = std::move(default_value);
  return spec;
}

TEST(Parameters, SchemaRejectsBadDeclarations) {
  ParameterSchema schema;
  schema.add(real_key("Alpha", "1"));
  EXPECT_THROW(schema.add(real_key("Alpha", "2")), std::logic_error);
  EXPECT_THROW(schema.add_ignored("Alpha", "why"), std::logic_error);
  EXPECT_THROW(schema.add(real_key("Beta", "x")), std::logic_error);

  KeySpec out_of_range = real_key("Gamma", "5");
  out_of_range.max = 3;
  EXPECT_THROW(schema.add(out_of_range), std::logic_error);

  KeySpec required_with_default = real_key("Delta", "1");
  required_with_default.required = true;
  EXPECT_THROW(schema.add(required_with_default), std::logic_error);

  KeySpec required_family = real_key("Zeta#", std::nullopt);
  required_family.required = true;
  EXPECT_THROW(schema.add(required_family), std::logic_error);

  schema.add_ignored("Epsilon", "why");
  EXPECT_THROW(schema.add(real_key("Epsilon", std::nullopt)), std::logic_error);
  EXPECT_THROW(schema.add_ignored("Epsilon", "again"), std::logic_error);

  // A schema without Physics: only core is active.
  ParameterSet set = parse_parameter_text("Alpha 2\n", "s.param", schema);
  EXPECT_EQ(problems_text(set), "");
  EXPECT_EQ(set.active_components(), std::set<std::string>{"core"});
  EXPECT_DOUBLE_EQ(set.real("Alpha"), 2.0);
}

TEST(Parameters, ReadsFiles) {
  const ParameterSchema schema = core_schema();
  // A name of this rank's own: every rank runs the test.
  const std::string name = "virial_test_params_" + std::to_string(::getpid()) + ".param";
  const std::filesystem::path path = std::filesystem::temp_directory_path() / name;
  {
    std::ofstream out(path);
    out << kRequired << "TimeBetSnapshot 0.5\n";
  }
  ParameterSet set = parse_parameter_file(path.string(), schema);
  EXPECT_EQ(problems_text(set), "");
  EXPECT_EQ(set.file(), path.string());
  EXPECT_DOUBLE_EQ(set.real("TimeBetSnapshot"), 0.5);
  std::filesystem::remove(path);

  try {
    parse_parameter_file(path.string(), schema);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos);
  }
}

}  // namespace
}  // namespace virial
