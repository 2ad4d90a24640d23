// SPDX-License-Identifier: GPL-3.0-or-later
// Scenarios (`simulate --scenario FILE`): timed events that change the robot while it walks. One
// event per line, `#` starts a comment, blank lines are ignored:
//   T detach M CONNECTOR                      unbolt module M's connector; the part on the other side leaves
//   T attach M CONNECTOR N CONNECTOR ROTATION bolt module N (the root of a detached part) to M
//   T fail M limp|freeze                      M stops talking; its joint goes limp or holds its angle
//   T loss M CONNECTOR FRACTION               the link at M's connector drops this fraction of hormones
//   T clock M PPM                             M's clock runs PPM parts per million fast (negative: slow)
// T is the simulated time in seconds. Events are checked against the robot as it will be when they
// happen (a detach needs a bolted connector, an attach two free ones in different parts).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

enum class ScenarioEventKind { Detach, Attach, Fail, Loss, Clock };
std::string kindName(ScenarioEventKind kind);  // "detach", …
enum class FailureMode { Limp, Freeze };

struct ScenarioEvent {
  double time = 0;  // s
  ScenarioEventKind kind = ScenarioEventKind::Detach;
  int module = 0;
  Connector connector = Connector::Front;
  int other = 0;                                // attach: the module bolted on
  Connector otherConnector = Connector::Front;  // attach
  int rotation = 0;                             // attach: the mating rotation seen from `module`
  FailureMode failure = FailureMode::Limp;      // fail
  double fraction = 0;                          // loss: 0..1
  double ppm = 0;                               // clock
  int line = 0;
  std::string text;  // the line as written, for reports
};

struct Scenario {
  std::string sourceFile;
  std::vector<ScenarioEvent> events;  // in time order (the file's order among equal times)

  bool changesWiring() const;  // has a detach or an attach
  bool changesClocks() const;  // has a clock event
};

// Parses and checks a scenario for `robot`. Throws Error naming file:line and the problem.
Scenario parseScenario(const std::string& text, const std::string& fileName, const RobotDescription& robot);
Scenario readScenarioFile(const std::filesystem::path& file, const RobotDescription& robot);

// Largest |PPM| a clock event may give: 10 % fast or slow.
inline constexpr double kMaxClockPpm = 100000;

}  // namespace hormodular
