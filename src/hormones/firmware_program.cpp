// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/firmware_program.hpp"

#include <cstdio>
#include <memory>
#include <mutex>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/gait/cpg.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/hormones/module_program.hpp"
#include "hormones/hormone_frames.hpp"
#include "hormones/tree_program.hpp"
#include "module.h"

namespace hormodular {

// The module firmware (module.h) and the C++ programs: the same joint limit, link timeout and rule.
static_assert(HM_JOINT_LIMIT_DEG == kJointLimitDeg, "the joint limit: module.h and oscillator.hpp disagree");
static_assert(HM_LINK_TIMEOUT_STEPS == kLinkTimeoutSteps, "the link timeout: module.h and module_program.hpp disagree");
static_assert(HM_RULE_INPUTS == kRuleInputCount && HM_RULE_OUTPUTS == kRuleOutputCount &&
                  HM_RULE_MAX_HIDDEN == kMaxRuleHidden,
              "the rule's size: module.h and module_rule.hpp disagree");

namespace {

// The gait tables as the firmware's flash holds them, made from a gait library.
struct FirmwareGaits {
  std::vector<hm_gait_configuration> configurations;
  std::vector<hm_gait_entry> entries;
  hm_gait_folder folder{};
};

// A rule everywhere consults no table: its firmware carries none.
std::shared_ptr<const FirmwareGaits> firmwareGaits(const GaitLibrary& library, const GaitModel& model) {
  auto gaits = std::make_shared<FirmwareGaits>();
  const bool coupled = model.name() == "cpg";
  const bool tables = ruleOf(model) == nullptr;
  for (const auto& [signature, table] : library.tables) {
    if (!tables) break;
    const auto frequency = library.frequencies.find(signature);
    if (!frequency) continue;  // GaitLibrary::find finds nothing there either
    hm_gait_configuration configuration{};
    configuration.signature = signature;
    configuration.frequency_hz = static_cast<float>(*frequency);
    configuration.first_entry = static_cast<std::uint16_t>(gaits->entries.size());
    for (const auto& [key, params] : table.rows()) {
      hm_gait_entry entry{};
      entry.key = key;
      entry.amplitude = static_cast<float>(params.amplitude);
      entry.offset = static_cast<float>(params.offset);
      entry.phase_deg = static_cast<float>(params.phase);
      entry.coupling = coupled ? static_cast<float>(extraValue(model, params, 0)) : 0.0f;
      gaits->entries.push_back(entry);
    }
    configuration.entry_count = static_cast<std::uint16_t>(gaits->entries.size() - configuration.first_entry);
    gaits->configurations.push_back(configuration);
  }
  gaits->folder.configurations = gaits->configurations.data();
  gaits->folder.configuration_count = static_cast<std::uint16_t>(gaits->configurations.size());
  gaits->folder.entries = gaits->entries.data();
  return gaits;
}

// The rule as the firmware holds it: its parameters as floats.
struct FirmwareRule {
  std::vector<float> parameters;
  hm_rule rule{};
};

std::shared_ptr<const FirmwareRule> firmwareRule(const ModuleRule& rule) {
  auto r = std::make_shared<FirmwareRule>();
  for (double p : rule.parameters()) r->parameters.push_back(static_cast<float>(p));
  r->rule.hidden = static_cast<std::uint8_t>(rule.hidden());
  r->rule.parameters = r->parameters.data();
  return r;
}

// The rule every module of the run evaluates: the run's under `rule:FILE`, else the default gait's.
const ModuleRule& runsRule(const ModuleProgramSetup& setup) {
  const ModuleRule* everywhere = ruleOf(*setup.gaitModel);
  return everywhere ? *everywhere : *setup.defaultRule;
}

std::uint8_t firmwareModel(const GaitModel& model) {
  return ruleOf(model) ? HM_MODEL_RULE : model.name() == "cpg" ? HM_MODEL_CPG : HM_MODEL_SINUSOID;
}

std::string floatLiteral(float value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9gf", static_cast<double>(value));  // 9 digits: the float exactly
  std::string literal = text;
  if (literal.find_first_of(".e") == std::string::npos) literal.insert(literal.size() - 1, ".0");
  return literal;
}

class FirmwareProgram final : public ModuleProgram {
 public:
  FirmwareProgram(const ModuleProgramSetup& setup, std::shared_ptr<const FirmwareGaits> gaits,
                  std::shared_ptr<const FirmwareRule> rule)
      : gaits_(std::move(gaits)),
        rule_(std::move(rule)),
        coupled_(firmwareModel(*setup.gaitModel) != HM_MODEL_SINUSOID) {
    hm_module_init(&module_, gaits_ ? &gaits_->folder : nullptr, &rule_->rule, firmwareModel(*setup.gaitModel),
                   setup.defaultGait ? 1 : 0, static_cast<float>(setup.linkLatency));
  }

  void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) override {
    const Orientation& o = sensors.orientation;
    hm_module_set_orientation(&module_, {quarterTurnCode(o.roll), quarterTurnCode(o.pitch), quarterTurnCode(o.yaw)});
    orientationTrusted_ = sensors.orientationTrusted;
    if (clock.startPhase) hm_module_set_start_phase(&module_, static_cast<float>(*clock.startPhase));
    for (Connector c : kAllConnectors) {
      const auto slot = static_cast<std::uint8_t>(code(c));
      for (const Hormone& h : ports[slot].input)
        for (std::uint8_t byte : encodeHormoneFrame(h))
          hm_module_receive(&module_, slot, byte, static_cast<float>(h.arrivedAt));
      ports[slot].input.clear();
    }
    hm_module_communicate(&module_, static_cast<std::int32_t>(clock.step), static_cast<float>(clock.time));
    for (Connector c : kAllConnectors) {
      hm_port& port = module_.ports[code(c)];
      hm_frame_reader reader{};
      for (std::uint8_t i = 0; i < port.outbox_length; ++i)
        if (hm_frame_reader_put(&reader, port.outbox[i], 0.0f) == HM_FRAME_DONE)
          if (auto hormone = decodeHormoneFrame(reader.frame)) ports[code(c)].output.push_back(*hormone);
      port.outbox_length = 0;
    }
  }

  double control(const ModuleClock& clock, const ModuleSensors&) override {
    return hm_module_control(&module_, static_cast<float>(clock.time));
  }

  ModuleStatus status() const override {
    ModuleStatus s;
    const hm_module& m = module_;
    if (m.has_local_id) {
      s.localId = LocalId::fromValue(m.local_id);
      s.role = m.root              ? ModuleRole::Head
               : m.used_count == 1 ? ModuleRole::Leg
               : m.used_count >= 3 ? ModuleRole::Shoulder
                                   : ModuleRole::Limb;
    }
    if (m.has_signature) s.configuration = m.signature;
    if (m.has_key) s.key = m.key;
    if (m.discovered_step != HM_NO_STEP) s.discoveredStep = m.discovered_step;
    if (m.running) {
      OscillatorParams params{m.amplitude, m.offset, m.phase_deg};
      if (coupled_) params.extra = {m.coupling};
      s.parameters = params;
    }
    s.gait = m.origin == HM_ORIGIN_TABLE     ? GaitOrigin::Table
             : m.origin == HM_ORIGIN_DEFAULT ? GaitOrigin::Default
             : m.origin == HM_ORIGIN_RULE    ? GaitOrigin::Rule
                                             : GaitOrigin::None;
    s.isHead = m.root != 0;
    s.orientationTrusted = orientationTrusted_;
    return s;
  }

  std::optional<double> sharedPhase(double time) const override {
    float phase = 0;
    if (!hm_module_shared_phase(&module_, static_cast<float>(time), &phase)) return std::nullopt;
    return phase;
  }

  FirmwareFrameCounts counts() const {
    return {module_.frames_dropped, module_.frames_overflow, module_.frames_ignored};
  }

 private:
  std::shared_ptr<const FirmwareGaits> gaits_;
  std::shared_ptr<const FirmwareRule> rule_;
  bool coupled_;
  bool orientationTrusted_ = true;
  hm_module module_{};
};

}  // namespace

bool firmwareRunsGaitModel(const std::string& model) {
  return model == "sinusoid" || model == "cpg" || model.rfind("rule:", 0) == 0;
}

ModuleProgramFactory firmwareModuleProgram() {
  // The tables are made once per gait library and model, and shared by every module.
  struct Cache {
    std::shared_ptr<const GaitLibrary> library;
    GaitModelPtr model;
    std::shared_ptr<const FirmwareGaits> gaits;
    GaitModelPtr ruleModel;
    ModuleRulePtr defaultRule;
    std::shared_ptr<const FirmwareRule> rule;
    std::mutex mutex;  // modules may be made on several threads (--threads)
  };
  auto cache = std::make_shared<Cache>();
  return [cache](const ModuleProgramSetup& setup) -> std::unique_ptr<ModuleProgram> {
    if (!firmwareRunsGaitModel(setup.gaitModel->name()))
      throw Error("the module firmware runs the " + std::string(kFirmwareGaitModelsText) + " gait model, not " +
                  setup.gaitModel->name());
    const std::lock_guard lock(cache->mutex);
    if (setup.gaits && (cache->library != setup.gaits || cache->model != setup.gaitModel)) {
      cache->library = setup.gaits;
      cache->model = setup.gaitModel;
      cache->gaits = firmwareGaits(*setup.gaits, *setup.gaitModel);
    }
    if (!cache->rule || cache->ruleModel != setup.gaitModel || cache->defaultRule != setup.defaultRule) {
      cache->ruleModel = setup.gaitModel;
      cache->defaultRule = setup.defaultRule;
      cache->rule = firmwareRule(runsRule(setup));
    }
    return std::make_unique<FirmwareProgram>(setup, setup.gaits ? cache->gaits : nullptr, cache->rule);
  };
}

std::string firmwareGaitSource(const GaitLibrary& library, const GaitModel& model, const std::string& folder,
                               const ModuleRule& defaultRule) {
  if (!library.protocol.usesIndex())
    throw Error({folder, 0}, "the module firmware speaks the tree protocol; this folder is keyed for the " +
                                 library.protocol.name() + " protocol");
  if (!firmwareRunsGaitModel(model.name()))
    throw Error({folder, 0}, "its tables are for the " + model.name() + " gait model; the module firmware runs " +
                                 kFirmwareGaitModelsText);
  const auto gaits = firmwareGaits(library, model);
  const ModuleRule& rule = ruleOf(model) ? *ruleOf(model) : defaultRule;
  const std::size_t bytes =
      gaits->entries.size() * kFirmwareEntryBytes + gaits->configurations.size() * kFirmwareConfigurationBytes;
  const std::size_t ruleBytes = firmwareRuleBytes(rule);
  if (bytes + ruleBytes > kFirmwareTableLimitBytes)
    throw Error({folder, 0}, "its gait tables take " + std::to_string(bytes) + " bytes of flash (" +
                                 std::to_string(gaits->configurations.size()) + " configurations, " +
                                 std::to_string(gaits->entries.size()) + " modules) and the rule " +
                                 std::to_string(ruleBytes) + "; the module firmware holds at most " +
                                 std::to_string(kFirmwareTableLimitBytes) + " bytes of tables and rule");
  const std::string ruleName = ruleOf(model) ? model.name() : "the default gait";
  std::string c = "/* Written by hormodular module-firmware from " + folder + ": " +
                  std::to_string(gaits->configurations.size()) + " configurations, " +
                  std::to_string(gaits->entries.size()) + " modules, " + std::to_string(bytes) +
                  " bytes of tables; the rule of " + ruleName + ", " + std::to_string(rule.hidden()) +
                  " hidden units, " + std::to_string(ruleBytes) + " bytes. */\n#include \"module_gaits.h\"\n\n";
  c += "static const HM_FLASH hm_gait_configuration configurations[] = {\n";
  for (const auto& k : gaits->configurations)
    c += "    {0x" + signatureText(k.signature) + "ULL, " + floatLiteral(k.frequency_hz) + ", " +
         std::to_string(k.first_entry) + ", " + std::to_string(k.entry_count) + "},\n";
  if (gaits->configurations.empty()) c += "    {0, 0.0f, 0, 0},\n";  // C has no empty arrays
  c += "};\nstatic const HM_FLASH hm_gait_entry entries[] = {\n";
  for (const auto& e : gaits->entries)
    c += "    {" + std::to_string(e.key) + "ULL, " + floatLiteral(e.amplitude) + ", " + floatLiteral(e.offset) + ", " +
         floatLiteral(e.phase_deg) + ", " + floatLiteral(e.coupling) + "},\n";
  if (gaits->entries.empty()) c += "    {0, 0.0f, 0.0f, 0.0f, 0.0f},\n";
  c += "};\nstatic const HM_FLASH float rule_parameters[] = {";
  const auto floats = firmwareRule(rule);
  for (size_t i = 0; i < floats->parameters.size(); ++i)
    c += std::string(i % 6 == 0 ? "\n   " : "") + " " + floatLiteral(floats->parameters[i]) + ",";
  const std::uint8_t hm = firmwareModel(model);
  c += "\n};\nconst hm_gait_folder hm_module_gaits = {configurations, " + std::to_string(gaits->configurations.size()) +
       ", entries};\nconst uint8_t hm_module_gait_model = " +
       std::string(hm == HM_MODEL_RULE  ? "HM_MODEL_RULE"
                   : hm == HM_MODEL_CPG ? "HM_MODEL_CPG"
                                        : "HM_MODEL_SINUSOID") +
       ";\nconst hm_rule hm_module_rule = {" + std::to_string(rule.hidden()) + ", rule_parameters};\n";
  return c;
}

std::size_t firmwareRuleBytes(const ModuleRule& rule) {
  return sizeof(float) * rule.parameters().size();
}

std::optional<FirmwareFrameCounts> firmwareFrameCounts(const ModuleProgram& program) {
  if (const auto* firmware = dynamic_cast<const FirmwareProgram*>(&program)) return firmware->counts();
  return std::nullopt;
}

}  // namespace hormodular
