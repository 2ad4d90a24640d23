// SPDX-License-Identifier: GPL-3.0-or-later
// The seed's own files and tools, used as a user coming from the seed would (docs/spec.md §4, issue 11).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_runner.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = HORMODULAR_SOURCE_DIR;
const fs::path kRobots = kSource / "robots";
// The seed's gait folder, byte for byte, under the seed's own folder name (with a space).
const fs::path kSeedGaits = kSource / "tests/data/seed/data/gait tables";

nlohmann::json jsonOf(const CliResult& r) {
  const size_t start = r.out.find('{');
  if (start == std::string::npos) return {};
  return nlohmann::json::parse(r.out.substr(start));
}

void copyInto(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy(from, to, fs::copy_options::recursive);
}

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string read(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The robot file with its gait paths replaced.
std::string robotWithPaths(const std::string& robot, const std::string& folder, const std::string& frequencies) {
  std::string xml = read(kRobots / robot);
  const auto replace = [&xml](const std::string& tag, const std::string& value) {
    const size_t open = xml.find("<" + tag + ">");
    const size_t close = xml.find("</" + tag + ">");
    xml.replace(open + tag.size() + 2, close - open - tag.size() - 2, value);
  };
  replace("gaitTableFolder", folder);
  replace("frequencyTable", frequencies);
  return xml;
}

TEST(SeedFiles, TheSeedsGaitFolderDrivesEveryThesisRobot) {
  for (const auto& [robot, configuration] :
       {std::pair{"multidof-7-tripod.xml", 1}, {"multidof-9-quad.xml", 2}, {"multidof-11-2.xml", 0}}) {
    const auto r = runCli("simulate " + quoted((kRobots / robot).string()) + " --gaits " + quoted(kSeedGaits.string()) +
                          " --time 1.5 --json");
    ASSERT_EQ(r.exitCode, 0) << robot << ": " << r.out;
    const auto j = jsonOf(r);
    EXPECT_EQ(j["configuration_id"], configuration) << robot;
    EXPECT_EQ(j["discovery_steps"], configuration == 0 ? 6 : 4) << robot;
  }
}

// docs/spec.md §5: on MultiDof-11-2 the legs on the shoulder 31466 (7, 8) take the rows 83523/83524 of the
// seed's table, those on 70056 (9, 10) the rows 83521/83522.
TEST(SeedFiles, MultiDof11LegsTakeTheSeedsRows) {
  const auto r = runCli("simulate " + quoted((kRobots / "multidof-11-2.xml").string()) + " --gaits " +
                        quoted(kSeedGaits.string()) + " --time 1 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto modules = jsonOf(r)["modules"];
  EXPECT_EQ(modules[7]["key"], 83523);
  EXPECT_EQ(modules[8]["key"], 83524);
  EXPECT_EQ(modules[9]["key"], 83521);
  EXPECT_EQ(modules[10]["key"], 83522);
}

TEST(SeedFiles, RobotFilePathsResolveFromTheWorkingDirectoryWhenNothingIsBesideTheFile) {
  TempDir dir("hormodular-seed");
  copyInto(kSeedGaits, dir.path() / "data/gait tables");
  write(dir.path() / "robots/tripod.xml",
        robotWithPaths("multidof-7-tripod.xml", "data/gait tables/", "data/gait tables/frequencies.txt"));
  const auto r = runShell("cd " + quoted(dir.path().string()) + " && " + quoted(HORMODULAR_BINARY) +
                          " simulate robots/tripod.xml --time 1.5");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("<gaitTableFolder> \"data/gait tables/\" resolved from the working directory"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("discovery    4 communication steps"), std::string::npos) << r.out;

  // Beside the robot file wins, without a note.
  copyInto(kSeedGaits, dir.path() / "robots/data/gait tables");
  const auto beside = runShell("cd " + quoted(dir.path().string()) + " && " + quoted(HORMODULAR_BINARY) +
                               " simulate robots/tripod.xml --time 1.5");
  ASSERT_EQ(beside.exitCode, 0) << beside.out;
  EXPECT_EQ(beside.out.find("resolved from the working directory"), std::string::npos) << beside.out;
}

TEST(SeedFiles, GaitsDirWithoutFrequenciesUsesTheRobotFilesFrequencyTable) {
  TempDir dir("hormodular-seed");
  copyInto(kSeedGaits / "multidof-7-tripod-gaittable.txt", dir.path() / "tables/multidof-7-tripod-gaittable.txt");
  copyInto(kSeedGaits / "frequencies.txt", dir.path() / "elsewhere/seed frequencies.txt");
  write(dir.path() / "tripod.xml", robotWithPaths("multidof-7-tripod.xml", "tables", "elsewhere/seed frequencies.txt"));
  const std::string discover = "discover " + quoted((dir.path() / "tripod.xml").string()) + " --gaits " +
                               quoted((dir.path() / "tables").string()) + " --json";
  const auto frequencyOf = [](const CliResult& r) { return jsonOf(r)["modules"][0]["parameters"][3].get<double>(); };

  // Nothing in DIR: the robot file's <frequencyTable> (the seed's row "1 1.26509"), and a note says
  // so.
  const auto fromRobotFile = runCli(discover);
  ASSERT_EQ(fromRobotFile.exitCode, 0) << fromRobotFile.out;
  EXPECT_DOUBLE_EQ(frequencyOf(fromRobotFile), 1.26509);
  EXPECT_NE(fromRobotFile.out.find("no frequencies.txt here: the frequencies come from " +
                                   (dir.path() / "elsewhere/seed frequencies.txt").string()),
            std::string::npos)
      << fromRobotFile.out;

  // DIR's own frequencies.txt wins over the robot file's, without a note.
  write(dir.path() / "tables/frequencies.txt", "0 0.25\n1 0.5\n2 0.75\n");
  const auto fromFolder = runCli(discover);
  ASSERT_EQ(fromFolder.exitCode, 0) << fromFolder.out;
  EXPECT_DOUBLE_EQ(frequencyOf(fromFolder), 0.5);
  EXPECT_EQ(fromFolder.out.find("the frequencies come from"), std::string::npos) << fromFolder.out;

  fs::remove(dir.path() / "tables/frequencies.txt");
  fs::remove(dir.path() / "elsewhere/seed frequencies.txt");
  const auto missing = runCli(discover);
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.out.find("no frequency table (looked for"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("seed frequencies.txt"), std::string::npos) << missing.out;
}

TEST(SeedFiles, TwoTablesForOneConfigurationAreAnError) {
  TempDir dir("hormodular-seed");
  fs::copy(kSeedGaits, dir.path(), fs::copy_options::recursive);
  fs::copy(kSeedGaits / "multidof-7-tripod-gaittable.txt", dir.path() / "T1.txt");
  const auto r = runCli("simulate " + quoted((kRobots / "multidof-7-tripod.xml").string()) + " --gaits " +
                        quoted(dir.path().string()) + " --time 1");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("a second gait table for configuration 1"), std::string::npos) << r.out;
}

// The seed's open-loop files: one "A O Phi" row per module, the frequency on the command line.
TEST(SeedFiles, OpenLoopFileWithoutAFrequencyRowTakesFrequency) {
  TempDir dir("hormodular-seed");
  write(dir.path() / "gait_table_straight_2_modules_pp.txt", "60 0 0\n60 0 120\n");
  write(dir.path() / "with-row.genotype", "60 0 0\n60 0 120\n0.5\n");
  const std::string robot = quoted((kRobots / "kusanagi-2.xml").string());
  const auto seed =
      runCli("simulate " + robot + " --open-loop --params " +
             quoted((dir.path() / "gait_table_straight_2_modules_pp.txt").string()) + " --frequency 1 --time 4 --json");
  ASSERT_EQ(seed.exitCode, 0) << seed.out;
  const double distance = jsonOf(seed)["distance_m"].get<double>();
  EXPECT_GT(distance, 0.08);  // the thesis' TestMovement: more than 10 cm in 10 s; here 4 s

  // --frequency overrides a genotype's frequency row: the same run, bit for bit.
  const auto overridden =
      runCli("simulate " + robot + " --open-loop --params " + quoted((dir.path() / "with-row.genotype").string()) +
             " --frequency 1 --time 4 --json");
  ASSERT_EQ(overridden.exitCode, 0) << overridden.out;
  EXPECT_EQ(jsonOf(overridden)["distance_m"].get<double>(), distance);
  // Its own row (0.5 Hz) otherwise: another gait.
  const auto ownRow = runCli("simulate " + robot + " --open-loop --params " +
                             quoted((dir.path() / "with-row.genotype").string()) + " --time 4 --json");
  ASSERT_EQ(ownRow.exitCode, 0) << ownRow.out;
  EXPECT_NE(jsonOf(ownRow)["distance_m"].get<double>(), distance);

  const auto noFrequency = runCli("simulate " + robot + " --open-loop --params " +
                                  quoted((dir.path() / "gait_table_straight_2_modules_pp.txt").string()) + " --time 1");
  EXPECT_NE(noFrequency.exitCode, 0);
  EXPECT_NE(noFrequency.out.find("gait_table_straight_2_modules_pp.txt:2: the last line must hold the frequency"),
            std::string::npos)
      << noFrequency.out;
  EXPECT_NE(noFrequency.out.find("--frequency F"), std::string::npos) << noFrequency.out;
  for (const char* bad : {"nan", "inf", "-1", "1e300"}) {
    const auto r = runCli("simulate " + robot + " --open-loop --params " +
                          quoted((dir.path() / "with-row.genotype").string()) + " --frequency " + bad + " --time 1");
    EXPECT_NE(r.exitCode, 0) << bad;
    EXPECT_NE(r.out.find("error: --frequency: " + std::string(bad)), std::string::npos) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("(expected a number in [0, 10] Hz)"), std::string::npos) << bad << ": " << r.out;
  }
}

TEST(SeedFiles, IdTakesWhatIDcalculatorTook) {
  EXPECT_EQ(runCli("id \"((L,90), X, (R, 270), X)\"").out, "82644\n");
  EXPECT_EQ(runCli("id \"(B,1), X, X, X\"").out, "83510\n");
  const auto ambiguous = runCli("id \"(B,1), X, (R,270), X\"");
  EXPECT_NE(ambiguous.exitCode, 0);
  EXPECT_NE(ambiguous.out.find("ambiguous rotations"), std::string::npos) << ambiguous.out;
}

// The thesis' listing (software.tex): vectorToTable(v, 7, 80, 45, 360, 1.5, 1).
constexpr const char* kThesisTripodVector =
    "v = [ 0.434181, 0.845216, 0.470191, -0.846046, 0.790331, -0.264226, 0.857843, -0.527548, "
    "-0.67852,\n"
    "0.917075, -0.306737, 0.164061, 0.190244, -0.522919, -0.411536, -0.44878, -0.689907, 0.402322, "
    "0.159478,\n"
    "-0.348137, 0.579257, 0.0460117];\n";

TEST(SeedFiles, NormalisedVectorsAsTheThesisPrintedThem) {
  TempDir dir("hormodular-seed");
  write(dir.path() / "v.txt", kThesisTripodVector);
  const std::string robot = quoted((kRobots / "multidof-7-tripod.xml").string());
  const auto r = runCli(
      "genotype-to-table --protocol thesis --normalized --bounds "
      "A=0:80,O=-45:45,PHI=0:360,F=0:1.5 " +
      quoted((dir.path() / "v.txt").string()) + " " + robot + " -o " + quoted((dir.path() / "out").string()));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  // Every gene, by hand: a normalised g in [-1, 1] is lo + (g + 1) / 2 · (hi − lo) of its bound; the
  // genes run A O Phi per module index, then f. Each module's row is found by its thesis key.
  std::vector<double> v;
  {
    std::string text = kThesisTripodVector;
    text = text.substr(text.find('[') + 1);
    for (char& c : text)
      if (c == ',' || c == ']' || c == ';') c = ' ';
    std::istringstream numbers(text);
    for (double g; numbers >> g;) v.push_back(g);
  }
  ASSERT_EQ(v.size(), 22u);
  const auto mapped = [](double g, double lo, double hi) { return lo + (g + 1) / 2 * (hi - lo); };
  const auto keys = nlohmann::json::parse(runCli("discover --protocol thesis --json " + robot).out)["modules"];
  std::map<long, std::array<double, 3>> rows;
  {
    std::istringstream table(read(dir.path() / "out/T1.txt"));
    for (std::string line; std::getline(table, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      long key = 0;
      std::array<double, 3> row{};
      fields >> key >> row[0] >> row[1] >> row[2];
      rows[key] = row;
    }
  }
  ASSERT_EQ(keys.size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    const long key = keys[i]["key"].get<long>();
    ASSERT_TRUE(rows.count(key)) << "module " << i << " key " << key;
    EXPECT_NEAR(rows[key][0], mapped(v[3 * i], 0, 80), 1e-9) << "module " << i << " A";
    EXPECT_NEAR(rows[key][1], mapped(v[3 * i + 1], -45, 45), 1e-9) << "module " << i << " O";
    EXPECT_NEAR(rows[key][2], mapped(v[3 * i + 2], 0, 360), 1e-9) << "module " << i << " Phi";
  }
  EXPECT_NEAR(rows[31466][0], 57.36724, 1e-9);  // module 0, the head: (0.434181 + 1) / 2 · 80
  const std::string frequencies = read(dir.path() / "out/frequencies.txt");
  std::istringstream fLines(frequencies);
  double f = -1;
  for (std::string line; std::getline(fLines, line);)
    if (!line.empty() && line[0] != '#') {
      std::istringstream fields(line);
      double id = 0;
      fields >> id >> f;
    }
  EXPECT_NEAR(f, mapped(v[21], 0, 1.5), 1e-9) << frequencies;

  // A vector genotype-to-table refuses, writing nothing: its message.
  const auto refused = [&](const std::string& name, const std::string& vector) {
    write(dir.path() / name, vector);
    const fs::path out = dir.path() / ("out-" + name);
    const auto refusal = runCli("genotype-to-table --normalized " + quoted((dir.path() / name).string()) + " " + robot +
                                " -o " + quoted(out.string()));
    EXPECT_NE(refusal.exitCode, 0) << name;
    EXPECT_FALSE(fs::exists(out)) << name;
    return refusal.out;
  };
  const std::string wrongCount = refused("short.txt", "0.1, 0.2, 0.3\n");
  EXPECT_NE(wrongCount.find("short.txt:1: expected 22 genes for 7 modules (A O Phi per module, then f), found 3"),
            std::string::npos)
      << wrongCount;

  // A gene left out between two commas is not a shorter vector; a gene outside [-1, 1] is named.
  std::string doubled = kThesisTripodVector;
  doubled.replace(doubled.find(", "), 2, ", ,");
  const std::string leftOut = refused("doubled.txt", doubled);
  EXPECT_NE(leftOut.find("doubled.txt:1: two separators with no number between them"), std::string::npos) << leftOut;
  std::string outside = kThesisTripodVector;
  outside.replace(outside.find("0.434181"), 8, "1.434181");
  const std::string beyond = refused("outside.txt", outside);
  EXPECT_NE(beyond.find("outside.txt: module 0 A: normalised 1.434181 is outside [-1, 1]"), std::string::npos)
      << beyond;
}

TEST(Discover, ReportsEveryModuleAndItsParameters) {
  const auto r = runCli("discover " + quoted((kRobots / "multidof-11-2.xml").string()) + " --gaits " +
                        quoted((kSource / "gaits/tree").string()) + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = jsonOf(r);
  EXPECT_EQ(j["protocol"], "tree");
  EXPECT_EQ(j["configuration_name"], "MultiDof-11-2");
  EXPECT_EQ(j["configuration"].get<std::string>().size(), 16u);
  EXPECT_EQ(j["discovery_steps"], 6);
  EXPECT_LE(j["max_payload_bytes"].get<int>(), 16);
  ASSERT_EQ(j["modules"].size(), 11u);
  EXPECT_EQ(j["modules"][1]["role"], "head");
  EXPECT_EQ(j["modules"][1]["discovered_step"], 4);
  EXPECT_EQ(j["modules"][10]["discovered_step"], 7);
  // The parameters are the genotype's, by module index, and the folder's frequency.
  const auto genotype = read(kSource / "gaits/tree/multidof-11-2.genotype");
  EXPECT_EQ(j["modules"][0]["parameters"].size(), 4u);
  EXPECT_NE(genotype.find(formatNumber(j["modules"][0]["parameters"][0].get<double>())), std::string::npos);

  const auto thesis =
      jsonOf(runCli("discover " + quoted((kRobots / "multidof-11-2.xml").string()) + " --protocol thesis --json"));
  EXPECT_EQ(thesis["configuration"], "MultiDof-11-2");
  EXPECT_EQ(thesis["modules"][7]["key"], 83523);
  const auto bad = runCli("discover " + quoted((kRobots / "multidof-11-2.xml").string()) + " --protocol seed");
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.out.find("\"seed\" is not a protocol (thesis or tree)"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace hormodular::testing
