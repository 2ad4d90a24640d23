// SPDX-License-Identifier: GPL-3.0-or-later
// The module rule (gait/module_rule.hpp): its inputs from a place, its network and outputs, its
// file (written and read back bit for bit, every bad file an error naming the line), the round-3
// travelling wave as a rule, and rule:FILE as a gait model.
#include "hormodular/gait/module_rule.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "error_text.hpp"
#include "hormodular/gait/cpg.hpp"

namespace hormodular {
namespace {

using testing::errorOf;

// The input named `name` (ruleInputNames()), so the tests read as the file's inputs line.
double input(const RuleInputs& x, const std::string& name) {
  for (int i = 0; i < kRuleInputCount; ++i)
    if (ruleInputNames()[static_cast<size_t>(i)] == name) return x[static_cast<size_t>(i)];
  ADD_FAILURE() << "no input " << name;
  return std::nan("");
}

RulePlace childOf(Connector parentConnector, Connector own, int rotation) {
  RulePlace place;
  place.parentConnector = parentConnector;
  place.ownConnector = own;
  place.rotation = rotation;
  return place;
}

TEST(RuleInputs, TheRootOfThreeChildrenAndHeightFour) {
  RulePlace root;
  root.root = true;
  root.children = 3;
  root.subtreeHeight = 4;
  const RuleInputs x = ruleInputs(root);
  EXPECT_EQ(input(x, "root"), 1);
  EXPECT_EQ(input(x, "leaf"), 0);
  EXPECT_EQ(input(x, "children"), 1);          // 3 / 3
  EXPECT_EQ(input(x, "subtree_height"), 0.5);  // 4 / 8
  EXPECT_EQ(input(x, "rest_height"), 0);
  for (const char* name : {"from_front", "from_right", "from_back", "from_left", "by_front", "by_right", "by_back",
                           "by_left", "rotation_cos", "rotation_sin"})
    EXPECT_EQ(input(x, name), 0) << name << ": the root hangs from nothing";
  // Lying as its frame: the world's up is the module's z.
  EXPECT_EQ(input(x, "up_x"), 0);
  EXPECT_EQ(input(x, "up_y"), 0);
  EXPECT_EQ(input(x, "up_z"), 1);
}

TEST(RuleInputs, ALeafSaysWhichConnectorsItHangsByOneHot) {
  for (Connector parent : kAllConnectors)
    for (Connector own : kAllConnectors) {
      RulePlace place = childOf(parent, own, 0);
      place.restHeight = 6;
      const RuleInputs x = ruleInputs(place);
      SCOPED_TRACE(std::string(name(parent)) + " to " + std::string(name(own)));
      EXPECT_EQ(input(x, "root"), 0);
      EXPECT_EQ(input(x, "leaf"), 1);
      EXPECT_EQ(input(x, "children"), 0);
      EXPECT_EQ(input(x, "rest_height"), 0.75);
      for (Connector c : kAllConnectors) {
        EXPECT_EQ(input(x, "from_" + std::string(name(c))), c == parent ? 1 : 0);
        EXPECT_EQ(input(x, "by_" + std::string(name(c))), c == own ? 1 : 0);
      }
    }
}

TEST(RuleInputs, TheMatingRotationIsItsCosineAndSine) {
  const std::pair<double, double> expected[] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (int rotation = 0; rotation < 4; ++rotation) {
    const RuleInputs x = ruleInputs(childOf(Connector::Front, Connector::Back, rotation));
    EXPECT_EQ(input(x, "rotation_cos"), expected[rotation].first) << rotation;
    EXPECT_EQ(input(x, "rotation_sin"), expected[rotation].second) << rotation;
  }
}

TEST(RuleInputs, UpIsTheWorldsVerticalInTheModulesFrame) {
  // Yaw is about X (docs/spec.md §3.3): a quarter turn brings the module's y up.
  RulePlace place;
  place.orientation = Orientation{0, 0, 90};
  RuleInputs x = ruleInputs(place);
  EXPECT_EQ(input(x, "up_x"), 0);
  EXPECT_EQ(input(x, "up_y"), 1);
  EXPECT_EQ(input(x, "up_z"), 0);
  place.orientation = Orientation{0, 180, 0};  // upside down
  x = ruleInputs(place);
  EXPECT_EQ(input(x, "up_z"), -1);
  // Roll (about z) leaves up where it is.
  place.orientation = Orientation{90, 0, 0};
  x = ruleInputs(place);
  EXPECT_EQ(input(x, "up_z"), 1);
}

TEST(ModuleRule, ParameterCountIsFrequencyUnitsAndOutputs) {
  EXPECT_EQ(ModuleRule::parameterCount(0), 1 + 4 * 19);
  EXPECT_EQ(ModuleRule::parameterCount(2), 1 + 2 * 19 + 4 * (2 + 19));
  EXPECT_EQ(ModuleRule::parameterCount(kMaxRuleHidden), 1 + 32 * 19 + 4 * (32 + 19));
  EXPECT_EQ(ModuleRule(3).parameters().size(), static_cast<size_t>(ModuleRule::parameterCount(3)));
  EXPECT_EQ(errorOf([] { ModuleRule::parameterCount(-1); }), "a rule has 0 to 32 hidden units, not -1");
  EXPECT_EQ(errorOf([] { ModuleRule::parameterCount(33); }), "a rule has 0 to 32 hidden units, not 33");
}

TEST(ModuleRule, FromParametersRefusesTheWrongSizeAndWeightsThatAreNotFinite) {
  std::vector<double> p(static_cast<size_t>(ModuleRule::parameterCount(1)), 0.5);
  EXPECT_EQ(ModuleRule::fromParameters(1, p).parameters(), p);
  EXPECT_EQ(errorOf([&] { ModuleRule::fromParameters(0, p); }),
            "a rule with 0 hidden units has 77 parameters, not 100");
  EXPECT_EQ(errorOf([&] { ModuleRule::fromParameters(2, p); }),
            "a rule with 2 hidden units has 123 parameters, not 100");
  EXPECT_EQ(errorOf([] { ModuleRule::fromParameters(0, {}); }), "a rule with 0 hidden units has 77 parameters, not 0");
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    p[40] = bad;
    const std::string error = errorOf([&] { ModuleRule::fromParameters(1, p); });
    EXPECT_EQ(error.rfind("rule parameter 40 is ", 0), 0u) << error;
    EXPECT_NE(error.find("not a finite number"), std::string::npos) << error;
  }
}

TEST(ModuleRule, ZeroWeightsSwing45DegreesInPhaseAtOnePointOneTwoFiveHertz) {
  const ModuleRule rule(2);
  EXPECT_DOUBLE_EQ(rule.frequencyHz(), 1.125);
  for (const RulePlace& place : {RulePlace{}, childOf(Connector::Left, Connector::Right, 3)}) {
    const RuleOutputs out = rule.evaluate(place);
    EXPECT_DOUBLE_EQ(out.amplitudeDeg, 45);
    EXPECT_EQ(out.offsetDeg, 0);
    EXPECT_EQ(out.lagDeg, 0);
    EXPECT_DOUBLE_EQ(out.coupling, 10);
  }
}

// The parameters' order (docs/spec.md §4.7): frequency, each unit's input weights and bias, then
// each output's hidden weights, input (skip) weights and bias.
TEST(ModuleRule, TheNetworkIsHiddenTanhUnitsPlusSkipWeightsThenTheOutputsMaps) {
  std::vector<double> p(static_cast<size_t>(ModuleRule::parameterCount(1)), 0.0);
  const size_t unit = 1, amplitude = unit + 19, offset = amplitude + 20, lag = offset + 20, coupling = lag + 20;
  p[0] = 2;                      // frequency weight
  p[unit + 0] = 2;               // unit 1 from "root"
  p[unit + 18] = 0.5;            // unit 1's bias
  p[amplitude + 0] = 1;          // amplitude from unit 1
  p[amplitude + 1 + 0] = 0.3;    // amplitude from "root" (skip)
  p[amplitude + 20 - 1] = -0.2;  // amplitude's bias
  p[offset + 1 + 17] = -0.7;     // offset from "up_z"
  p[lag + 1 + 5] = 0.4;          // lag from "from_front"
  p[lag + 0] = -1;               // lag from unit 1
  p[coupling + 20 - 1] = 1.5;    // coupling's bias
  const ModuleRule rule = ModuleRule::fromParameters(1, p);
  const auto sigmoid = [](double y) { return 1 / (1 + std::exp(-y)); };
  EXPECT_DOUBLE_EQ(rule.frequencyHz(), 0.25 + 1.75 * sigmoid(2));

  RulePlace root;
  root.root = true;
  RuleOutputs out = rule.evaluate(root);
  const double h = std::tanh(2 + 0.5);
  EXPECT_NEAR(out.amplitudeDeg, 90 * sigmoid(h + 0.3 - 0.2), 1e-12);
  EXPECT_NEAR(out.offsetDeg, 60 * std::tanh(-0.7), 1e-12);
  EXPECT_NEAR(out.lagDeg, 180 * std::tanh(-h), 1e-12);
  EXPECT_NEAR(out.coupling, 20 * sigmoid(1.5), 1e-12);

  const RulePlace child = childOf(Connector::Front, Connector::Back, 0);
  out = rule.evaluate(child);
  EXPECT_NEAR(out.amplitudeDeg, 90 * sigmoid(std::tanh(0.5) - 0.2), 1e-12);
  EXPECT_NEAR(out.lagDeg, 180 * std::tanh(0.4 - std::tanh(0.5)), 1e-12);
}

// The round-3 default gait: 50° about 0 at 1.5 Hz, +60° from the parent's front, −60° from its
// back, +90° from its left, −90° from its right, K 10/s.
TEST(ModuleRule, TheTravellingWaveRuleIsTheRoundThreeDefaultGait) {
  const ModuleRule wave = travellingWaveRule();
  EXPECT_EQ(wave.hidden(), 0);
  EXPECT_NEAR(wave.frequencyHz(), 1.5, 1e-12);
  const std::pair<Connector, double> lags[] = {
      {Connector::Front, 60}, {Connector::Back, -60}, {Connector::Left, 90}, {Connector::Right, -90}};
  for (const auto& [parent, lag] : lags)
    for (Connector own : kAllConnectors)
      for (int rotation = 0; rotation < 4; ++rotation) {
        const RuleOutputs out = wave.evaluate(childOf(parent, own, rotation));
        SCOPED_TRACE(std::string(name(parent)) + " " + std::string(name(own)) + " " + std::to_string(rotation));
        EXPECT_NEAR(out.amplitudeDeg, 50, 1e-12);
        EXPECT_EQ(out.offsetDeg, 0);
        EXPECT_NEAR(out.lagDeg, lag, 1e-12);
        EXPECT_NEAR(out.coupling, 10, 1e-12);
      }
  RulePlace root;
  root.root = true;
  root.children = 2;
  root.subtreeHeight = 3;
  root.orientation = Orientation{0, 90, 0};
  const RuleOutputs out = wave.evaluate(root);
  EXPECT_NEAR(out.amplitudeDeg, 50, 1e-12);
  EXPECT_EQ(out.lagDeg, 0);
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ModuleRule, ItsFileReadsBackBitForBit) {
  std::mt19937_64 random(37);
  for (int hidden : {0, 1, 5, kMaxRuleHidden}) {
    std::vector<double> p(static_cast<size_t>(ModuleRule::parameterCount(hidden)));
    for (double& w : p) {
      // Any finite double: random bits, drawn again when they are not finite.
      do {
        const std::uint64_t bits = random();
        std::memcpy(&w, &bits, sizeof w);
      } while (!std::isfinite(w));
    }
    p[0] = 5e-324;  // the smallest subnormal
    p[1] = -0.0;
    p[2] = std::numeric_limits<double>::max();
    p[3] = 0.1;
    const ModuleRule rule = ModuleRule::fromParameters(hidden, p);
    const std::string text = rule.text("a rule of " + std::to_string(hidden) + " hidden units\nseed 37");
    EXPECT_EQ(text.rfind("# a rule of ", 0), 0u);
    const ModuleRule back = ModuleRule::parse(text, "r.txt");
    EXPECT_EQ(back.hidden(), hidden);
    EXPECT_TRUE(sameBits(back.parameters(), p)) << "hidden " << hidden;
    EXPECT_EQ(back.text(), rule.text());
  }
}

TEST(ModuleRule, TheShippedRuleIsItsFileCompiledIn) {
  const ModuleRule& shipped = *shippedRule();
  EXPECT_EQ(shipped, ModuleRule::parse(shippedRuleText(), "gaits/default-rule.txt"));
  std::ifstream file(std::filesystem::path(HORMODULAR_SOURCE_DIR) / "gaits/default-rule.txt");
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), shippedRuleText());
  EXPECT_TRUE(sameBits(ModuleRule::parse(shipped.text(), "again").parameters(), shipped.parameters()));
}

// gaits/travelling-wave-rule.txt, which docs and tests run, stays the travelling wave (to the last
// bits of the C library's atanh: one ulp apart on some machines).
TEST(ModuleRule, TheShippedTravellingWaveFileIsTheTravellingWaveRule) {
  const ModuleRule file =
      ModuleRule::load(std::filesystem::path(HORMODULAR_SOURCE_DIR) / "gaits/travelling-wave-rule.txt");
  ASSERT_EQ(file.hidden(), 0);
  const std::vector<double> wave = travellingWaveRule().parameters();
  for (size_t i = 0; i < wave.size(); ++i) EXPECT_NEAR(file.parameters()[i], wave[i], 1e-15) << "parameter " << i;
}

// A valid rule of 0 hidden units, line by line: 1 hormodular-rule, 2 inputs, 3 hidden, 4 frequency,
// 5 amplitude, 6 offset, 7 lag, 8 coupling.
std::vector<std::string> validLines(int hidden = 0) {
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

std::string parseError(const std::vector<std::string>& lines) {
  return errorOf([&] { ModuleRule::parse(joined(lines), "r.txt"); });
}

std::string zeros(int count) {
  std::string text;
  for (int i = 0; i < count; ++i) text += " 0";
  return text;
}

TEST(RuleFile, EveryBadFileIsAnErrorNamingItsLine) {
  const std::string names = validLines()[1].substr(std::string("inputs ").size());
  struct Case {
    std::string what;
    std::vector<std::string> lines;
    std::string expected;
  };
  std::vector<Case> cases;
  const auto with = [](std::vector<std::string> lines, size_t at, const std::string& line) {
    lines[at] = line;
    return lines;
  };
  const auto without = [](std::vector<std::string> lines, size_t at) {
    lines.erase(lines.begin() + static_cast<long>(at));
    return lines;
  };
  const auto plus = [](std::vector<std::string> lines, const std::string& line) {
    lines.push_back(line);
    return lines;
  };
  const auto v = validLines();
  cases.push_back({"a row one short", with(v, 4, "amplitude" + zeros(18)),
                   "r.txt:5: amplitude has 18 numbers, not 19 (with 0 hidden units an output's row holds the 18 "
                   "inputs' weights and a bias)"});
  cases.push_back({"a row one long", with(v, 7, "coupling" + zeros(20)), "r.txt:8: coupling has 20 numbers, not 19"});
  cases.push_back({"rows for another hidden count", with(v, 2, "hidden 2"),
                   "r.txt:5: amplitude has 19 numbers, not 21 (with 2 hidden units an output's row holds the hidden "
                   "units' weights, the 18 inputs' weights and a bias)"});
  cases.push_back({"too many hidden units", with(v, 2, "hidden 33"),
                   "r.txt:3: hidden \"33\" is not one whole number of hidden units in [0, 32]"});
  cases.push_back({"a fraction of a unit", with(v, 2, "hidden 1.5"), "r.txt:3: hidden \"1.5\" is not one whole"});
  cases.push_back({"negative units", with(v, 2, "hidden -1"), "r.txt:3: hidden \"-1\" is not one whole"});
  cases.push_back({"two counts", with(v, 2, "hidden 0 1"), "r.txt:3: hidden \"0 1\" is not one whole"});
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e999", "-1e999", "0x10", "1,5", "one"})
    cases.push_back({std::string("a weight ") + bad, with(v, 5, "offset" + zeros(7) + " " + bad + zeros(11)),
                     "r.txt:6: offset: \"" + std::string(bad) + "\" is not a finite number"});
  cases.push_back({"a frequency of two weights", with(v, 3, "frequency 1 2"),
                   "r.txt:4: frequency has 2 numbers, not 1 (it is one weight)"});
  cases.push_back({"an unknown field", plus(v, "bias 0"),
                   "r.txt:9: unknown field \"bias\" (known: hormodular-rule, inputs, hidden, frequency, unit, "
                   "amplitude, offset, lag, coupling)"});
  cases.push_back({"another version", with(v, 0, "hormodular-rule 2"),
                   "r.txt:1: \"hormodular-rule 2\": this hormodular reads rules of version 1 (docs/spec.md §4.7), "
                   "not another version"});
  cases.push_back({"a version that is not a number", with(v, 0, "hormodular-rule one"),
                   "r.txt:1: \"hormodular-rule one\": this hormodular reads rules of version 1"});
  cases.push_back(
      {"no header first", without(v, 0), "r.txt:1: a rule file starts with \"hormodular-rule 1\", not \"inputs\""});
  cases.push_back({"the header twice", plus(v, "hormodular-rule 1"), "r.txt:9: hormodular-rule is given twice"});
  std::string swapped = names;
  std::swap(swapped[0], swapped[1]);  // "oroot …": another rule's inputs
  cases.push_back({"other inputs", with(v, 1, "inputs " + swapped),
                   "r.txt:2: inputs \"" + swapped + "\" are not version 1's inputs \"" + names + "\""});
  cases.push_back({"an input fewer", with(v, 1, "inputs root leaf"), "r.txt:2: inputs \"root leaf\" are not"});
  cases.push_back({"a missing row", without(v, 6), "r.txt: the rule has no lag"});
  cases.push_back({"missing rows", without(without(v, 3), 3), "r.txt: the rule has no frequency, amplitude"});
  cases.push_back({"a row twice", plus(v, v[6]), "r.txt:9: lag is given twice"});
  cases.push_back({"the inputs twice", plus(v, v[1]), "r.txt:9: inputs is given twice"});
  cases.push_back({"a row before hidden", with(with(v, 2, v[4]), 4, v[2]),
                   "r.txt:3: amplitude before hidden: say how many hidden units the rule has first"});
  cases.push_back({"an empty file", {}, "r.txt: not a rule file: it has no \"hormodular-rule 1\" line"});
  cases.push_back({"comments only", {"# a rule", "   # more"}, "r.txt: not a rule file"});
  const auto h1 = validLines(1);  // unit 1 on line 5
  cases.push_back({"a unit row too short", with(h1, 4, "unit 1" + zeros(3)),
                   "r.txt:5: unit 1 has 3 numbers, not 19 (a hidden unit's row holds its 18 inputs' weights and a "
                   "bias)"});
  cases.push_back({"a unit beyond the count", with(h1, 4, "unit 2" + zeros(19)),
                   "r.txt:5: unit \"2\" is not a hidden unit's number in [1, 1]"});
  cases.push_back({"a unit missing", without(h1, 4), "r.txt: the rule has no unit 1"});
  cases.push_back({"a unit twice", plus(h1, h1[4]), "r.txt:10: unit 1 is given twice"});
  for (const Case& c : cases) {
    const std::string error = parseError(c.lines);
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.what << ":\n  " << error;
  }
  // Comments, blank lines and spacing are free.
  std::vector<std::string> spaced = v;
  spaced.insert(spaced.begin(), "# a comment");
  spaced.insert(spaced.begin() + 3, "");
  spaced[6] = "\tamplitude" + zeros(18) + "   0.5  # the bias";
  EXPECT_EQ(parseError(spaced), "no error");
}

TEST(RuleFile, RuleColonFileIsAGaitModelOnTheCpgOscillator) {
  const auto dir = std::filesystem::temp_directory_path() / ("hormodular-rule-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "wave.txt").string();
  std::ofstream(file) << travellingWaveRule().text("the wave");
  const GaitModelPtr model = gaitModelOf("rule:" + file, "--gait-model");
  EXPECT_EQ(model->name(), "rule:" + file);
  ASSERT_NE(ruleOf(*model), nullptr);
  EXPECT_EQ(*ruleOf(*model), travellingWaveRule());
  EXPECT_EQ(model->extraColumns().size(), CpgGaitModel().extraColumns().size());
  EXPECT_EQ(ruleOf(*gaitModelOf("cpg")), nullptr);
  const OscillatorParams params = ruleParams(*model, RuleOutputs{50, 5, 60, 7}, 120);
  EXPECT_EQ(params.amplitude, 50);
  EXPECT_EQ(params.offset, 5);
  EXPECT_EQ(params.phase, 120);
  ASSERT_EQ(params.extra.size(), 1u);
  EXPECT_EQ(params.extra[0], 7);  // K is the rule's coupling

  EXPECT_EQ(errorOf([] { gaitModelOf("rule:", "--gait-model"); }),
            "--gait-model: \"rule:\" names no file (rule:FILE: a rule file of docs/spec.md §4.7)");
  EXPECT_EQ(errorOf([&] { gaitModelOf("rule:" + dir.string(), "--gait-model"); }),
            "--gait-model rule:" + dir.string() + ": a folder, not a rule file");
  EXPECT_EQ(errorOf([&] { gaitModelOf("rule:" + file + ".missing", "gait_model"); }),
            "gait_model rule:" + file + ".missing: no such rule file");
  std::ofstream(file) << "hormodular-rule 2\n";
  EXPECT_EQ(errorOf([&] { gaitModelOf("rule:" + file, "--gait-model"); }).rfind(file + ":1: ", 0), 0u);
  EXPECT_NE(errorOf([] { gaitModelOf("rules", "--gait-model"); }).find("\"rules\" is not a gait model"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hormodular
