// SPDX-License-Identifier: GPL-3.0-or-later
// Hormone protocols by name: what a protocol is to the rest of the program (its module program,
// how its gait folders are keyed and laid out, what it can run on), so that a new protocol is one
// ModuleProgram class plus one ProtocolDefinition and one registerProtocol() call. The library's
// discover, simulate and evolve paths take a Protocol value and never ask which one it is.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hormodular {

class ModuleProgram;
struct ModuleProgramSetup;

// How a protocol's gait folders are laid out: the thesis' T<configurationID>.txt files and a
// frequency table (configuration IDs below 10^6, thesis keys), or an index.txt naming one table
// per configuration signature (keys below 2^48).
enum class GaitFolderLayout { ConfigurationFiles, Index };

class ProtocolDefinition {
 public:
  virtual ~ProtocolDefinition() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;  // one line, for --help and docstrings
  // The program every module runs (identical in every module; it sees only its ports).
  virtual std::unique_ptr<ModuleProgram> makeProgram(const ModuleProgramSetup& setup) const = 0;
  virtual GaitFolderLayout folderLayout() const { return GaitFolderLayout::Index; }
  // The configuration as people read it (default: the signature's 16 hex digits).
  virtual std::string configurationText(std::uint64_t configuration) const;
  // Whether every module gets a key of its own (two equal keys are then a hash collision).
  virtual bool uniqueKeys() const { return true; }
  // What its programs cope with: modules on their own clocks with lossy links (the concurrent
  // transport), and a robot that changes while it walks (scenarios).
  virtual bool supportsConcurrent() const { return true; }
  virtual bool supportsScenarios() const { return true; }
  // What to tell a user whose robot it does not recognise, after the reason ("use --protocol tree").
  virtual std::string unrecognisedAdvice() const { return {}; }
};

// A protocol: a handle on its definition, compared by name.
class Protocol {
 public:
  explicit Protocol(std::shared_ptr<const ProtocolDefinition> definition);
  static Protocol thesis();  // the thesis' protocol: three robots, leg and head hormones
  static Protocol tree();    // any tree of modules
  std::string name() const { return name_; }
  const ProtocolDefinition& definition() const { return *definition_; }
  const std::shared_ptr<const ProtocolDefinition>& shared() const { return definition_; }
  bool usesIndex() const { return definition_->folderLayout() == GaitFolderLayout::Index; }
  bool operator==(const Protocol& other) const { return name_ == other.name_; }

 private:
  std::shared_ptr<const ProtocolDefinition> definition_;
  std::string name_;
};

// The protocols a name can choose (--protocol, run.json, a gait folder's index): thesis and tree,
// and any registered (the one registry form, hormodular/registry.hpp: a name given twice is refused).
void registerProtocol(const Protocol& protocol);
std::optional<Protocol> findProtocol(const std::string& name);
std::vector<std::string> protocolNames();
std::string protocolNamesText();  // "thesis or tree", "my-protocol, thesis or tree"
std::string protocolsHelp();      // "  thesis: …\n  tree: …\n"

std::string protocolName(const Protocol& protocol);  // protocol.name()
std::optional<Protocol> parseProtocol(const std::string& name);

}  // namespace hormodular
