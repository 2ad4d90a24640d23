// SPDX-License-Identifier: GPL-3.0-or-later
// Bad rule files (`--gait-model rule:FILE`, issue 37): every command that runs the modules refuses
// each with an error naming the file and line (or the flag), exits 1 and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_runner.hpp"
#include "hormodular/gait/module_rule.hpp"

namespace hormodular {
namespace {

using testing::CliResult;
using testing::runCli;
using testing::writeAll;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";

// The lines of a valid rule of `hidden` hidden units: hormodular-rule, inputs, hidden, frequency,
// then (unit rows and) amplitude, offset, lag, coupling.
std::vector<std::string> ruleLines(int hidden = 0) {
  std::vector<std::string> lines;
  std::istringstream text(ModuleRule(hidden).text());
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  return text;
}

struct BadRule {
  std::string name;  // the file's name
  std::string text;
  std::string error;  // what the message says after "FILE:"
};

std::vector<BadRule> badRules() {
  const auto v = ruleLines();
  const auto with = [&v](size_t at, const std::string& line) {
    auto lines = v;
    lines[at] = line;
    return joined(lines);
  };
  const auto without = [&v](size_t at) {
    auto lines = v;
    lines.erase(lines.begin() + static_cast<long>(at));
    return joined(lines);
  };
  std::string zeros18;
  for (int i = 0; i < 18; ++i) zeros18 += " 0";
  return {
      {"short-row.txt", with(4, "amplitude" + zeros18), "5: amplitude has 18 numbers, not 19"},
      {"wrong-hidden.txt", with(2, "hidden 3"), "5: amplitude has 19 numbers, not 22"},
      {"nan.txt", with(5, "offset nan" + zeros18), "6: offset: \"nan\" is not a finite number"},
      {"inf.txt", with(6, "lag" + zeros18 + " inf"), "7: lag: \"inf\" is not a finite number"},
      {"huge.txt", with(7, "coupling 1e999" + zeros18), "8: coupling: \"1e999\" is not a finite number"},
      {"unknown-field.txt", joined(v) + "momentum 0.9\n", "9: unknown field \"momentum\""},
      {"version-2.txt", with(0, "hormodular-rule 2"),
       "1: \"hormodular-rule 2\": this hormodular reads rules of version 1"},
      {"other-inputs.txt", with(1, "inputs root leaf depth"),
       "2: inputs \"root leaf depth\" are not version 1's inputs"},
      {"missing-row.txt", without(5), " the rule has no offset"},
      {"row-twice.txt", joined(v) + v[4] + "\n", "9: amplitude is given twice"},
      {"empty.txt", "", " not a rule file: it has no \"hormodular-rule 1\" line"},
  };
}

// Each command with the outputs it would write, so a refused run shows it wrote none.
struct Command {
  std::string args;    // before --gait-model
  std::string output;  // a file it would write ("" for none)
};

std::vector<Command> commands(const std::filesystem::path& dir) {
  const std::string trajectory = (dir / "trajectory.csv").string();
  const std::string video = (dir / "walk.mp4").string();
  return {
      {"simulate " + kTripod + " --time 1 --json --trajectory " + trajectory, trajectory},
      {"render " + kTripod + " --time 1 -o " + video, video},
      {"view " + kTripod, ""},
      {"drive " + kTripod + " --port /no/such/port --time 1", ""},
      {"discover " + kTripod + " --json", ""},
  };
}

void expectRefused(const Command& command, const std::string& gaitModel, const std::string& error) {
  const CliResult r = runCli(command.args + " --gait-model " + gaitModel);
  const std::string what = command.args.substr(0, command.args.find(' ')) + " --gait-model " + gaitModel;
  EXPECT_EQ(r.exitCode, 1) << what << "\n" << r.out;
  EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << what << ": the error comes first, nothing before it\n" << r.out;
  EXPECT_NE(r.out.find(error), std::string::npos) << what << "\n  expected: " << error << "\n  got: " << r.out;
  EXPECT_EQ(r.out.find('{'), std::string::npos) << what << ": no JSON report\n" << r.out;
  if (!command.output.empty()) {
    EXPECT_FALSE(std::filesystem::exists(command.output)) << what;
  }
}

TEST(HostileRuleFiles, EveryCommandRefusesEachBadRuleNamingTheFileAndLine) {
  testing::TempDir dir("hormodular-hostile-rules");
  for (const BadRule& bad : badRules()) {
    const std::string file = (dir.path() / bad.name).string();
    writeAll(file, bad.text);
    for (const Command& command : commands(dir.path()))
      expectRefused(command, "rule:" + file, "error: " + file + ":" + bad.error);
  }
}

TEST(HostileRuleFiles, NoFileAFolderAndAMissingFileNameTheFlag) {
  testing::TempDir dir("hormodular-hostile-rules");
  const std::string missing = (dir.path() / "no-such-rule.txt").string();
  for (const Command& command : commands(dir.path())) {
    expectRefused(command, "rule:", "error: --gait-model: \"rule:\" names no file");
    expectRefused(command, "rule:" + dir.path().string(),
                  "error: --gait-model rule:" + dir.path().string() + ": a folder, not a rule file");
    expectRefused(command, "rule:" + missing, "error: --gait-model rule:" + missing + ": no such rule file");
  }
}

// A rule runs on the tree protocol's places; the thesis protocol has none.
TEST(HostileRuleFiles, ARuleOnTheThesisProtocolIsRefused) {
  const std::string rule = kSource + "/gaits/default-rule.txt";
  for (const std::string& args : {"simulate " + kTripod + " --time 1 --protocol thesis",
                                  "simulate " + kTripod + " --time 1 --gaits " + kSource + "/gaits/thesis",
                                  "discover " + kTripod + " --protocol thesis"}) {
    const CliResult r = runCli(args + " --gait-model rule:" + rule);
    EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("error: --gait-model rule:" + rule +
                         ": a module rule runs on the tree protocol's places, not the thesis protocol"),
              std::string::npos)
        << args << "\n"
        << r.out;
  }
}

// The rule file is an input: no output may be written over it.
TEST(HostileRuleFiles, AnOutputOverTheRuleFileIsRefused) {
  testing::TempDir dir("hormodular-hostile-rules");
  const std::string rule = (dir.path() / "rule.txt").string();
  const std::string text = ModuleRule().text();
  writeAll(rule, text);
  const CliResult r = runCli("simulate " + kTripod + " --time 1 --gait-model rule:" + rule + " --trajectory " + rule);
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find("is also an input of this command"), std::string::npos) << r.out;
  EXPECT_EQ(testing::readAll(rule), text);
}

}  // namespace
}  // namespace hormodular
