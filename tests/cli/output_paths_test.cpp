// SPDX-License-Identifier: GPL-3.0-or-later
// Output files a command names after its inputs or its other outputs (a plot beside its CSV, the
// files beside an MJCF model): none may replace an input or another output.
#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using hormodular::testing::readAll;
using hormodular::testing::runCli;
using hormodular::testing::TempDir;
using hormodular::testing::writeAll;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";

TEST(OutputPaths, APlotNeverReplacesTheTrajectoryItIsDrawnFrom) {
  TempDir dir("hormodular-output-paths");
  // A trajectory CSV that happens to be named as one of the plots plot writes beside it.
  for (const char* name : {"path.png", "joints.png"}) {
    const fs::path csv = dir.path() / name;
    ASSERT_EQ(runCli("simulate " + kTripod + " --time 0.2 --trajectory " + csv.string()).exitCode, 0);
    const std::string before = readAll(csv);
    const auto r = runCli("plot " + csv.string() + " -o " + dir.path().string());
    EXPECT_EQ(r.exitCode, 1) << r.out;
    EXPECT_NE(r.out.find("is also an input of this command (" + csv.string() + ")"), std::string::npos) << r.out;
    EXPECT_EQ(readAll(csv), before);
    fs::remove(csv);
  }
}

TEST(OutputPaths, TheFilesBesideAnMjcfModelNeverReplaceAnInput) {
  TempDir dir("hormodular-output-paths");
  // A rough terrain comes as m-terrain.hfield beside m.xml: here that is the settings file's name.
  const fs::path settings = dir.path() / "m-terrain.hfield";
  writeAll(settings, "{\"friction\": 0.9}");
  const auto r = runCli("export-mjcf " + kTripod + " -o " + (dir.path() / "m.xml").string() + " --settings " +
                        settings.string() + " --terrain rough:0.01:0.5");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("is also an input of this command (" + settings.string() + ")"), std::string::npos) << r.out;
  EXPECT_EQ(readAll(settings), "{\"friction\": 0.9}");
  EXPECT_FALSE(fs::exists(dir.path() / "m.xml"));
  // Without the clash the model and its height field are written.
  fs::rename(settings, dir.path() / "settings.json");
  const auto ok = runCli("export-mjcf " + kTripod + " -o " + (dir.path() / "m.xml").string() + " --settings " +
                         (dir.path() / "settings.json").string() + " --terrain rough:0.01:0.5");
  EXPECT_EQ(ok.exitCode, 0) << ok.out;
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "m-terrain.hfield"));
}

TEST(OutputPaths, SimulateRefusesTheTrajectoryAndTheHormoneTraceInOneFile) {
  TempDir dir("hormodular-output-paths");
  const std::string file = (dir.path() / "out.csv").string();
  const auto r = runCli("simulate " + kTripod + " --time 0.2 --trajectory " + file + " --trace-hormones " +
                        dir.path().string() + "/./out.csv");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("--trace-hormones names the --trajectory file " + file + " too"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
