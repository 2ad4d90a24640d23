// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/scenario.hpp"

#include <algorithm>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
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

// Which module is the root of each part a detach cut off: the module on the far side of the cut
// (from the part that keeps the robot's centre module, or from the old part's root). Only a root
// may be bolted on elsewhere: an attach moves its whole part, and the centre's part never moves.
class DetachedParts {
 public:
  explicit DetachedParts(const RobotDescription& robot)
      : centre_(kinematicRoot(robot)), line_(static_cast<size_t>(robot.moduleCount()), 0) {}

  // `module` and `other` were bolted together until now (the event on `line`).
  void detached(const Wiring& wiring, int module, int other, int line) {
    const auto holds = [&](const std::vector<int>& part, int m) {
      return std::find(part.begin(), part.end(), m) != part.end();
    };
    const std::vector<int> side = wiring.partOf(module), otherSide = wiring.partOf(other);
    // The side that keeps the centre, or the old part's root, stays; the other side is a new part.
    const auto keeps = [&](const std::vector<int>& part) {
      return holds(part, centre_) || std::any_of(part.begin(), part.end(), [&](int m) { return isRoot(m); });
    };
    const int root = keeps(side) ? other : keeps(otherSide) ? module : other;
    line_[static_cast<size_t>(root)] = line;
  }
  // Throws Error unless `module` is the root of a part detached earlier.
  void checkAttachable(const Wiring& wiring, int module) const {
    const std::vector<int> part = wiring.partOf(module);
    const std::string who = "cannot attach module " + std::to_string(module);
    if (std::find(part.begin(), part.end(), centre_) != part.end())
      throw Error(who + ": its part holds the robot's centre (module " + std::to_string(centre_) +
                  "), which never moves; attach the root of a part detached earlier (the module on the far side of "
                  "its detach)");
    if (!isRoot(module)) {
      const auto root = std::find_if(part.begin(), part.end(), [&](int m) { return isRoot(m); });
      throw Error(who + ": it is not the root of its part" +
                  (root != part.end() ? " (module " + std::to_string(*root) + ", detached on line " +
                                            std::to_string(line_[static_cast<size_t>(*root)]) + ")"
                                      : std::string()));
    }
  }
  // `module`'s part is bolted on: it is no part's root any more.
  void attached(int module) { line_[static_cast<size_t>(module)] = 0; }

 private:
  bool isRoot(int module) const { return line_[static_cast<size_t>(module)] > 0; }
  int centre_;
  std::vector<int> line_;  // per module: the line of the detach that made it a part's root; 0: none
};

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
  DetachedParts detached(robot);
  std::vector<bool> failed(static_cast<size_t>(robot.moduleCount()), false);
  for (const ScenarioEvent& e : scenario.events) {
    const SourceLocation where{fileName, e.line};
    try {
      switch (e.kind) {
        case ScenarioEventKind::Detach: {
          const Connection gone = wiring.detach(e.module, e.connector);
          detached.detached(wiring, e.module, gone.module, e.line);
          break;
        }
        case ScenarioEventKind::Attach: {
          const Wiring before = wiring;
          wiring.attach(e.module, e.connector, e.other, e.otherConnector, e.rotation);
          detached.checkAttachable(before, e.other);
          detached.attached(e.other);
          break;
        }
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
