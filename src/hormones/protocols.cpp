// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/protocols.hpp"

#include "hormodular/error.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/registry.hpp"
#include "hormones/thesis_program.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular {

namespace {

class ThesisDefinition final : public ProtocolDefinition {
 public:
  std::string name() const override { return "thesis"; }
  std::string help() const override {
    return "the thesis' leg and head hormones: its three robots, keyed by configuration";
  }
  std::unique_ptr<ModuleProgram> makeProgram(const ModuleProgramSetup& setup) const override {
    return std::make_unique<ThesisProgram>(setup);
  }
  GaitFolderLayout folderLayout() const override { return GaitFolderLayout::ConfigurationFiles; }
  std::string configurationText(std::uint64_t configuration) const override {
    return protocol::configurationName(static_cast<int>(configuration));
  }
  bool uniqueKeys() const override { return false; }  // the legs of one limb kind share a key
  bool supportsConcurrent() const override { return false; }
  bool supportsScenarios() const override { return false; }
  std::string unrecognisedAdvice() const override { return "use --protocol tree"; }
};

class TreeDefinition final : public ProtocolDefinition {
 public:
  std::string name() const override { return "tree"; }
  std::string help() const override { return "any tree of modules, keyed by its signature (the default)"; }
  std::unique_ptr<ModuleProgram> makeProgram(const ModuleProgramSetup& setup) const override {
    return std::make_unique<TreeProgram>(setup);
  }
};

Registry<ProtocolDefinition>& registry() {
  static Registry<ProtocolDefinition> protocols("protocol", {Protocol::thesis().shared(), Protocol::tree().shared()});
  return protocols;
}

}  // namespace

std::string ProtocolDefinition::configurationText(std::uint64_t configuration) const {
  return signatureText(configuration);
}

Protocol::Protocol(std::shared_ptr<const ProtocolDefinition> definition) : definition_(std::move(definition)) {
  if (!definition_) throw Error("a protocol needs a definition");
  name_ = definition_->name();
  if (name_.empty() || name_.find_first_of(" \t\r\n") != std::string::npos)
    throw Error("a protocol's name must be one word, got \"" + name_ + "\"");
}

Protocol Protocol::thesis() {
  static const Protocol thesis(std::make_shared<ThesisDefinition>());
  return thesis;
}

Protocol Protocol::tree() {
  static const Protocol tree(std::make_shared<TreeDefinition>());
  return tree;
}

void registerProtocol(const Protocol& protocol) {
  registry().add(protocol.shared());
}

std::optional<Protocol> findProtocol(const std::string& name) {
  if (auto definition = registry().find(name)) return Protocol(std::move(definition));
  return std::nullopt;
}

std::vector<std::string> protocolNames() {
  return registry().names();
}

std::string protocolNamesText() {
  return registry().namesText();
}

std::string protocolsHelp() {
  return registry().helpText();
}

std::string protocolName(const Protocol& protocol) {
  return protocol.name();
}

std::optional<Protocol> parseProtocol(const std::string& name) {
  return findProtocol(name);
}

}  // namespace hormodular
