// SPDX-License-Identifier: GPL-3.0-or-later
// The validated, immutable description of a modular robot: modules, orientations, connections.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/topology/connector.hpp"
#include "hormodular/topology/local_id.hpp"
#include "hormodular/topology/orientation.hpp"

namespace hormodular {

struct Connection {
  Connector local = Connector::Front;
  int module = 0;  // index of the remote module
  Connector remote = Connector::Front;
  int rotation = 0;  // mating rotation seen from this module (0..3), computed from the orientations
  int line = 0;      // line of the connection in the robot file (0 when built in code)
};

struct ModuleDescription {
  int index = 0;
  Orientation orientation;
  std::array<std::optional<Connection>, kConnectorCount> connections;  // by code(Connector)
  LocalId localId = LocalId::fromValue(0);
  int line = 0;

  int usedConnectors() const;
  const std::optional<Connection>& at(Connector c) const { return connections[code(c)]; }
};

// A raw, unchecked description as written (by the XML reader or by code). validate() turns it into
// a RobotDescription or throws an Error that names the line and the problem. Orientations and
// mating rotations may be left out where the others determine them: a module without an orientation
// is placed through a connection to an already placed module whose mating rotation is written on
// either side; when no module has an orientation, module 0 is 0 0 0.
struct RobotDraft {
  struct DraftConnection {
    Connector local = Connector::Front;
    int module = 0;
    Connector remote = Connector::Front;
    std::optional<int> declaredRotation;  // the orientation attribute, when written
    int line = 0;
  };
  struct DraftModule {
    int index = 0;
    // Left out, it is derived from a placed neighbour and the connection's mating rotation (docs/spec.md §3.1).
    std::optional<Orientation> orientation;
    std::vector<DraftConnection> connections;
    int line = 0;
  };

  std::string name;
  std::string sourceFile;  // for error messages
  int line = 0;            // line of <ModularRobot>
  std::vector<DraftModule> modules;
  std::optional<std::filesystem::path> gaitTableFolder;
  std::optional<std::filesystem::path> frequencyTable;
  std::optional<std::string> serialPort;
};

class RobotDescription {
 public:
  static std::shared_ptr<const RobotDescription> validate(const RobotDraft& draft);

  const std::string& name() const { return name_; }
  const std::string& sourceFile() const { return sourceFile_; }
  const std::vector<ModuleDescription>& modules() const { return modules_; }
  const ModuleDescription& module(int index) const { return modules_.at(static_cast<size_t>(index)); }
  int moduleCount() const { return static_cast<int>(modules_.size()); }
  const std::optional<std::filesystem::path>& gaitTableFolder() const { return gaitTableFolder_; }
  const std::optional<std::filesystem::path>& frequencyTable() const { return frequencyTable_; }
  const std::optional<std::string>& serialPort() const { return serialPort_; }

 private:
  RobotDescription() = default;
  std::string name_;
  std::string sourceFile_;
  std::vector<ModuleDescription> modules_;  // modules_[i].index == i
  std::optional<std::filesystem::path> gaitTableFolder_;
  std::optional<std::filesystem::path> frequencyTable_;
  std::optional<std::string> serialPort_;
};

using RobotPtr = std::shared_ptr<const RobotDescription>;

struct LoadedRobot {
  RobotPtr robot;
  Diagnostics notes;  // ignored seed tags and the like
};

// Reads and validates a robot file (docs/spec.md §3.1). Relative paths inside are resolved against the
// file's folder and, when nothing is there, against the working directory (with a note). Throws Error with the file and
// line of the first problem.
LoadedRobot loadRobotFile(const std::filesystem::path& file);
// Same, from text in memory; `fileName` and `baseDir` are used for messages and relative paths.
LoadedRobot parseRobotXml(const std::string& xml, const std::string& fileName, const std::filesystem::path& baseDir);

}  // namespace hormodular
