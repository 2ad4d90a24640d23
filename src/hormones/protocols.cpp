// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/protocols.hpp"

#include <map>
#include <mutex>

#include "hormodular/error.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormones/thesis_program.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular {

namespace {

class ThesisDefinition final : public ProtocolDefinition {
 public:
  std::string name() const override { return "thesis"; }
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
  std::unique_ptr<ModuleProgram> makeProgram(const ModuleProgramSetup& setup) const override {
    return std::make_unique<TreeProgram>(setup);
  }
};

struct Registry {
  std::mutex mutex;
  std::map<std::string, Protocol> protocols;
  Registry() {
    protocols.emplace("thesis", Protocol::thesis());
    protocols.emplace("tree", Protocol::tree());
  }
};

Registry& registry() {
  static Registry instance;
  return instance;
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
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  r.protocols.insert_or_assign(protocol.name(), protocol);
}

std::optional<Protocol> findProtocol(const std::string& name) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  if (const auto it = r.protocols.find(name); it != r.protocols.end()) return it->second;
  return std::nullopt;
}

std::vector<std::string> protocolNames() {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, protocol] : r.protocols) names.push_back(name);
  return names;
}

std::string protocolNamesText() {
  const auto names = protocolNames();
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

std::string protocolName(const Protocol& protocol) {
  return protocol.name();
}

std::optional<Protocol> parseProtocol(const std::string& name) {
  return findProtocol(name);
}

}  // namespace hormodular
