// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/scenario.hpp"

#include <algorithm>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

std::string kindName(ScenarioEventKind kind) {
  switch (kind) {
    case ScenarioEventKind::Detach:
      return "detach";
    case ScenarioEventKind::Attach:
      return "attach";
    case ScenarioEventKind::Fail:
      return "fail";
    case ScenarioEventKind::Loss:
      return "loss";
    case ScenarioEventKind::Clock:
      return "clock";
  }
  return "?";
}

bool Scenario::changesWiring() const {
  return std::any_of(events.begin(), events.end(), [](const ScenarioEvent& e) {
    return e.kind == ScenarioEventKind::Detach || e.kind == ScenarioEventKind::Attach;
  });
}

bool Scenario::changesClocks() const {
  return std::any_of(events.begin(), events.end(),
                     [](const ScenarioEvent& e) { return e.kind == ScenarioEventKind::Clock; });
}

namespace {

const char* const kFormat =
    "expected `T detach M CONNECTOR`, `T attach M CONNECTOR N CONNECTOR ROTATION`, `T fail M limp|freeze`, "
    "`T loss M CONNECTOR FRACTION` or `T clock M PPM`";

class LineReader {
 public:
  LineReader(std::vector<std::string> words, SourceLocation where, const RobotDescription& robot)
      : words_(std::move(words)), where_(std::move(where)), robot_(robot) {}

  void expectCount(size_t count, const std::string& kind) const {
    if (words_.size() != count)
      throw Error(where_, "`" + kind + "` takes " + std::to_string(count - 2) + " values after the time, got " +
                              std::to_string(words_.size() - 2) + " (" + kFormat + ")");
  }
  double number(size_t i, const NumberRule& rule, const std::string& what) const {
    return readNumber(words_.at(i), rule, where_, what);
  }
  int module(size_t i) const {
    return static_cast<int>(number(i, NumberRule::wholeBetween(0, robot_.moduleCount() - 1), "module"));
  }
  Connector connector(size_t i) const {
    const auto c = parseConnector(words_.at(i));
    if (!c) throw Error(where_, "\"" + words_.at(i) + "\" is not a connector (front, right, back, left)");
    return *c;
  }
  const std::string& word(size_t i) const { return words_.at(i); }

 private:
  std::vector<std::string> words_;
  SourceLocation where_;
  const RobotDescription& robot_;
};

ScenarioEvent parseLine(const std::vector<std::string>& words, const SourceLocation& where,
                        const RobotDescription& robot) {
  if (words.size() < 2) throw Error(where, kFormat);
  const LineReader read(words, where, robot);
  ScenarioEvent e;
  e.line = where.line;
  e.time = read.number(0, NumberRule::between(0, 1e6, " s"), "event time");
  const std::string& kind = words[1];
  if (kind == "detach") {
    read.expectCount(4, kind);
    e.kind = ScenarioEventKind::Detach;
    e.module = read.module(2);
    e.connector = read.connector(3);
  } else if (kind == "attach") {
    read.expectCount(7, kind);
    e.kind = ScenarioEventKind::Attach;
    e.module = read.module(2);
    e.connector = read.connector(3);
    e.other = read.module(4);
    e.otherConnector = read.connector(5);
    e.rotation = static_cast<int>(read.number(6, NumberRule::wholeBetween(0, 3), "mating rotation"));
  } else if (kind == "fail") {
    read.expectCount(4, kind);
    e.kind = ScenarioEventKind::Fail;
    e.module = read.module(2);
    if (read.word(3) == "limp")
      e.failure = FailureMode::Limp;
    else if (read.word(3) == "freeze")
      e.failure = FailureMode::Freeze;
    else
      throw Error(where, "\"" + read.word(3) + "\": a failing joint goes `limp` or `freeze`s");
  } else if (kind == "loss") {
    read.expectCount(5, kind);
    e.kind = ScenarioEventKind::Loss;
    e.module = read.module(2);
    e.connector = read.connector(3);
    e.fraction = read.number(4, NumberRule::between(0, 1), "fraction of hormones lost");
  } else if (kind == "clock") {
    read.expectCount(4, kind);
    e.kind = ScenarioEventKind::Clock;
    e.module = read.module(2);
    e.ppm = read.number(3, NumberRule::between(-kMaxClockPpm, kMaxClockPpm, " ppm"), "clock drift");
  } else {
    throw Error(where, "\"" + kind + "\" is not an event (" + kFormat + ")");
  }
  return e;
}

}  // namespace

Scenario parseScenario(const std::string& text, const std::string& fileName, const RobotDescription& robot) {
  Scenario scenario;
  scenario.sourceFile = fileName;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string content = line.substr(0, line.find('#'));
    std::istringstream in(content);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.empty()) continue;
    ScenarioEvent e = parseLine(words, {fileName, number}, robot);
    const auto first = content.find_first_not_of(" \t");
    const auto last = content.find_last_not_of(" \t");
    e.text = content.substr(first, last - first + 1);
    scenario.events.push_back(e);
  }
  std::stable_sort(scenario.events.begin(), scenario.events.end(),
                   [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.time < b.time; });
  // Check each event against the robot as the events before it leave it.
  Wiring wiring(robot);
  std::vector<bool> failed(static_cast<size_t>(robot.moduleCount()), false);
  for (const ScenarioEvent& e : scenario.events) {
    const SourceLocation where{fileName, e.line};
    try {
      switch (e.kind) {
        case ScenarioEventKind::Detach:
          wiring.detach(e.module, e.connector);
          break;
        case ScenarioEventKind::Attach:
          wiring.attach(e.module, e.connector, e.other, e.otherConnector, e.rotation);
          break;
        case ScenarioEventKind::Fail:
          if (failed[static_cast<size_t>(e.module)])
            throw Error("module " + std::to_string(e.module) + " has already failed");
          failed[static_cast<size_t>(e.module)] = true;
          break;
        case ScenarioEventKind::Loss:
        case ScenarioEventKind::Clock:
          break;
      }
    } catch (const Error& error) {
      throw Error(where, error.message());
    }
  }
  return scenario;
}

Scenario readScenarioFile(const std::filesystem::path& file, const RobotDescription& robot) {
  return parseScenario(readTextFile(file), file.string(), robot);
}

}  // namespace hormodular
