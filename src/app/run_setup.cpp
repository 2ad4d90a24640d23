// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/run_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/hormones/firmware_program.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/viz/render.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular::app {

namespace {

struct GaitSource {
  std::filesystem::path folder;
  std::vector<std::filesystem::path> frequencyTables;
};

// Where the gait tables come from: --gaits DIR (each of them), else the robot file's
// <gaitTableFolder>. The frequencies: DIR/frequencies.txt, else the robot file's <frequencyTable>
// (which names it, any name).
std::vector<GaitSource> gaitSources(const RunRequest& args, const RobotDescription& robot) {
  std::vector<GaitSource> sources;
  for (const auto& folder : args.gaits) sources.push_back({folder, frequencyTablesFor(folder, robot)});
  // A module program of your own takes no gait tables, nor the protocol of the robot file's:
  // simulate runs it as discover does.
  // Nor does a module rule (rule:FILE), which runs in every module whatever the tables say.
  if (sources.empty() && robot.gaitTableFolder() && !args.program && !isRuleSpec(args.gaitModel))
    sources.push_back(
        {*robot.gaitTableFolder(), {robot.frequencyTable().value_or(frequencyTablePath(*robot.gaitTableFolder()))}});
  return sources;
}

}  // namespace

std::vector<std::filesystem::path> frequencyTablesFor(const std::filesystem::path& gaits,
                                                      const RobotDescription& robot) {
  std::vector<std::filesystem::path> tables{frequencyTablePath(gaits)};
  if (robot.frequencyTable()) tables.push_back(*robot.frequencyTable());
  return tables;
}

void checkFirmwareProtocol(const std::string& named, const Protocol& protocol, OptionStyle style) {
  if (protocol != Protocol::tree())
    throw Error(named + ": the module firmware speaks the tree protocol, not the " + protocol.name() +
                " protocol (give " + spelled("--gaits", style) + " a tree-protocol gait folder, such as gaits/tree)");
}

ModuleProgramFactory firmwareProgramFor(const Protocol& protocol, const GaitModel* model, OptionStyle style) {
  const std::string named = spelled("--program", style) + " firmware";
  checkFirmwareProtocol(named, protocol, style);
  if (model && !firmwareRunsGaitModel(model->name()))
    throw Error(named + ": the module firmware runs the " + kFirmwareGaitModelsText + " gait model, not " +
                model->name());
  return firmwareModuleProgram();
}

GaitModelPtr chooseGaitModel(const std::string& option, const GaitLibrary& gaits, OptionStyle style) {
  const auto& models = gaitModels();
  const std::string named = spelled("--gait-model", style);
  if (option.empty()) return models.get(gaits.gaitModel);
  auto model = gaitModelOf(option, named);
  if (!ruleOf(*model)) checkGaitModelRuns(gaits, *model, named + " " + option);
  return model;
}

void checkRuleProtocol(const std::string& gaitModel, const Protocol& protocol, OptionStyle style) {
  if (protocol != Protocol::tree())
    throw Error(spelled("--gait-model", style) + " " + gaitModel +
                ": a module rule runs on the tree protocol's places, not the " + protocol.name() + " protocol");
}

Protocol chooseProtocol(const std::string& option, const std::optional<std::filesystem::path>& gaitFolder,
                        OptionStyle style) {
  if (!option.empty()) {
    const auto protocol = parseProtocol(option);
    if (!protocol)
      throw Error(spelled("--protocol", style) + ": \"" + option + "\" is not a protocol (" + protocolNamesText() +
                  ")");
    return *protocol;
  }
  return gaitFolder && std::filesystem::is_directory(*gaitFolder) ? gaitFolderProtocol(*gaitFolder) : Protocol::tree();
}

void addFolderFiles(const std::filesystem::path& folder, std::vector<std::filesystem::path>* files) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file()) files->push_back(entry.path());
}

GlBackend glBackendFromEnvironment() {
  const char* name = std::getenv("HORMODULAR_GL");
  const auto backend = parseGlBackend(name ? name : "");
  if (!backend) throw Error(std::string("HORMODULAR_GL=") + name + ": expected egl or osmesa");
  return *backend;
}

void refuseOutputOverInput(const PreparedRun& run, const std::string& output) {
  if (!output.empty()) hormodular::refuseOutputOverInput(output, run.inputs);
}

namespace {

// The concurrent transport's options, as the caller spells them.
std::string transportNames(OptionStyle style) {
  return spelled("--loss", style) + ", " + spelled("--duplicate", style) + ", " + spelled("--latency-ms", style) +
         ", " + spelled("--drift-ppm", style) + ", " + spelled("--random-phase", style);
}

// How the caller gives a genotype: "--open-loop --params GENOTYPE" (the CLI), genotype= (Python).
std::string genotypeOption(OptionStyle style) {
  return style == OptionStyle::Cli ? "--open-loop --params GENOTYPE" : "genotype=FILE or an array";
}

// Every number of the request within its option's rule.
void checkRequestNumbers(const RunRequest& args) {
  const OptionStyle style = args.style;
  options::time().check(args.time, style);
  options::commPeriod().check(args.commPeriod, style);
  if (args.controlPeriod) options::controlPeriod().check(*args.controlPeriod, style);
  options::imuNoise().check(args.imuNoise, style);
  options::seed().check(static_cast<double>(args.seed), style);
  if (args.frequency) options::frequency().check(*args.frequency, style);
  options::loss().check(args.transport.loss, style);
  options::duplicate().check(args.transport.duplicate, style);
  options::latencyMs().check(args.transport.latencyMs, style);
  options::driftPpm().check(args.transport.driftPpm, style);
}

// The robot, the settings and the run's timing; every file the run reads goes to run.inputs.
void loadRunInputs(const RunRequest& args, Diagnostics* notes, PreparedRun& run) {
  run.inputs = {args.robot, args.params, args.sim.settingsFile};
  for (const auto& folder : args.gaits) addFolderFiles(folder, &run.inputs);
  if (!args.scenario.empty()) run.inputs.push_back(args.scenario);
  if (isRuleSpec(args.gaitModel)) run.inputs.push_back(args.gaitModel.substr(5));
  checkRequestNumbers(args);
  run.loaded = loadRequestedRobot(args.robot, args.robotGiven);
  notes->insert(notes->end(), run.loaded.notes.begin(), run.loaded.notes.end());
  if (const auto& folder = run.loaded.robot->gaitTableFolder()) addFolderFiles(*folder, &run.inputs);
  if (const auto& frequencies = run.loaded.robot->frequencyTable()) run.inputs.push_back(*frequencies);
  run.settings = args.sim.resolve();
  run.options.duration = args.time;
  run.options.controlPeriod = args.controlPeriod;  // unset: the timestep
  run.options.communicationPeriod = args.commPeriod;
  run.options.imu = ImuSettings{args.imuNoise, args.seed};
}

bool hasGenotype(const RunRequest& args) {
  return !args.params.empty() || !args.paramsText.empty();
}

// One thing drives the joints: a module program, the firmware, a genotype or a controller of the
// caller's own; with a genotype or a controller, the hormone controller's options do not apply.
void checkWhatDrivesTheJoints(const RunRequest& args) {
  const OptionStyle style = args.style;
  const auto named = [style](const std::string& flag) { return spelled(flag, style); };
  if (args.program && args.firmware)
    throw Error(named("--program") + " firmware runs the module firmware, not a module program of your own");
  if (args.program && args.controller)
    throw Error("a run takes either a module program or a controller of its own, not both");
  if (!args.openLoop && hasGenotype(args)) throw Error(named("--params") + " needs " + named("--open-loop"));
  if (args.frequency && !hasGenotype(args))
    throw Error(named("--frequency") + " applies to a genotype (" + genotypeOption(style) + ")");
  if (!args.openLoop && !args.controller) return;
  const std::string what = args.controller ? std::string("a controller of your own") : named("--open-loop");
  if (args.openLoop && args.controller) throw Error("a run takes either a genotype or a controller, not both");
  if (args.openLoop && !hasGenotype(args))
    throw Error(named("--open-loop") + " needs " + spelledWith("--params", "GENOTYPE", style) +
                " (one \"A O Phi\" line per module, then f)");
  if (args.program || args.firmware || args.emulateModules)
    throw Error("a module program runs in the hormone controller, not with " + what);
  if (!args.protocol.empty()) throw Error(named("--protocol") + " applies to the hormone controller, not to " + what);
  if (!args.gaitModel.empty() || args.noDefaultGait)
    throw Error(named("--gait-model") + " and " + named("--no-default-gait") +
                " apply to the hormone controller, not to " + what +
                (args.openLoop ? " (its genotype runs as the sinusoid)" : ""));
  if (args.imuNoise != 0 && args.openLoop)
    throw Error(named("--imu-noise") + " applies to the hormone controller (its modules read their IMU), not to " +
                what);
  if (!args.scenario.empty()) throw Error(named("--scenario") + " applies to the hormone controller, not to " + what);
  if (args.transport.concurrent() || args.transport.threads)
    throw Error(transportNames(style) + " and " + named("--threads") + " apply to the hormone controller, not to " +
                what);
}

void useOpenLoopGait(const RunRequest& args, Diagnostics* notes, PreparedRun& run) {
  const int modules = run.loaded.robot->moduleCount();
  const Genotype genotype = args.paramsText.empty()
                                ? readGenotype(args.params, modules, notes, true, args.frequency)
                                : parseGenotype(args.paramsText, "genotype", modules, notes, true, args.frequency);
  run.gaitFrequency = genotype.frequency;
  run.description = "open-loop gait from " + (args.paramsText.empty() ? args.params : std::string("a genotype array"));
  run.makeController = [genotype] { return std::make_unique<OpenLoopController>(genotype); };
}

// The protocol the modules speak, and the scenario they follow (which it must be able to follow).
Protocol hormoneProtocol(const RunRequest& args, const std::vector<GaitSource>& sources, PreparedRun& run) {
  const OptionStyle style = args.style;
  const Protocol protocol =
      chooseProtocol(args.protocol, sources.empty() ? std::nullopt : std::optional(sources.front().folder), style);
  if (args.scenario.empty()) return protocol;
  run.scenario = readScenarioFile(args.scenario, *run.loaded.robot);
  checkScenarioFitsRun(*run.scenario, run.options, run.settings.timestep, spelled("--time", style));
  if (!protocol.definition().supportsScenarios())
    throw Error(spelled("--scenario", style) + ": the " + protocol.name() + " protocol does not follow a robot that " +
                "changes (" + spelledWith("--protocol", "tree", style) + ", or a tree gait folder)");
  return protocol;
}

// The request's transport with the run's seed and period (concurrent when the scenario changes clocks).
TransportSettings hormoneTransport(const RunRequest& args, const Protocol& protocol, const PreparedRun& run) {
  const OptionStyle style = args.style;
  TransportSettings transport = args.transport;
  transport.seed = args.seed;
  transport.commPeriod = args.commPeriod;
  transport.forceConcurrent = run.scenario && run.scenario->changesClocks();
  if (transport.concurrent() && transport.threads)
    throw Error(spelled("--threads", style) + " runs the lock-step protocol on threads: it does not combine with " +
                transportNames(style) + " or clock events");
  if (transport.concurrent() && !protocol.definition().supportsConcurrent() && !args.program)
    throw Error("the concurrent transport (" + transportNames(style) + ", clock events): the " + protocol.name() +
                " protocol does not run on it (" + spelledWith("--protocol", "tree", style) + ")");
  return transport;
}

// The gait tables of every gait folder, merged, checked to cover the configuration the dry run found.
std::shared_ptr<GaitLibrary> hormoneGaitTables(const RunRequest& args, const std::vector<GaitSource>& sources,
                                               const Protocol& protocol, Diagnostics* notes, PreparedRun& run) {
  const OptionStyle style = args.style;
  auto gaits = std::make_shared<GaitLibrary>();
  gaits->protocol = protocol;
  if (sources.empty() && protocol.usesIndex()) {
    run.gaitSource = "no gait folder: " + spelledWith("--gaits", "DIR", style) + " or <gaitTableFolder>";
  } else if (run.outcome->configuration || run.scenario) {
    if (sources.empty())
      throw Error({run.loaded.robot->sourceFile(), 0},
                  "no gait tables: give " + spelledWith("--gaits", "DIR", style) +
                      ", or <gaitTableFolder> in the robot file (or run a genotype: " + genotypeOption(style) + ")");
    for (size_t i = 0; i < sources.size(); ++i) {
      const GaitLibrary more = readGaitLibrary(sources[i].folder, sources[i].frequencyTables, notes);
      if (i == 0)
        *gaits = more;
      else
        mergeGaitLibrary(*gaits, more, sources[i].folder.string());
      run.gaitSource += (i ? ", " : "") + sources[i].folder.string();
    }
    if (run.outcome->configuration && !args.program) {
      checkGaitLibraryCovers(*run.outcome, *gaits, run.gaitSource);
      run.gaitFrequency = gaits->frequencies.find(*run.outcome->configuration).value_or(0);
    }
  }
  return gaits;
}

// What every module runs (the protocol's program, the firmware or the caller's own), and its gait model.
ModuleProgramSetup hormoneProgram(const RunRequest& args, const Protocol& protocol,
                                  const std::shared_ptr<GaitLibrary>& gaits, PreparedRun& run) {
  ModuleProgramSetup setup{protocol, gaits};
  setup.gaitModel = chooseGaitModel(args.gaitModel, *gaits, args.style);
  setup.defaultGait = !args.noDefaultGait;
  // A tree configuration without a table runs the default gait the modules derive: its
  // frequency is known as well as a table's (a strip shows one period of it).
  if (const ModuleRule* rule = ruleOf(*setup.gaitModel); rule && !args.program)
    run.gaitFrequency = rule->frequencyHz();
  else if (run.gaitFrequency == 0 && setup.defaultGait && !args.program && !args.firmware &&
           protocol == Protocol::tree() && run.outcome->configuration &&
           !gaits->tables.count(*run.outcome->configuration))
    run.gaitFrequency = setup.defaultRule->frequencyHz();
  setup.program = args.firmware ? firmwareProgramFor(protocol, setup.gaitModel.get(), args.style) : args.program;
  run.description = "hormone controller";
  if (args.program) run.description = "hormone controller with a module program of your own";
  if (args.firmware) run.description = "hormone controller, every module running the module firmware (host build)";
  run.moduleProgram = args.firmware ? "firmware" : args.program ? "own" : "cpp";
  run.gaitModel = setup.gaitModel;
  run.defaultGait = setup.defaultGait;
  return setup;
}

// --emulate-modules runs the module firmware as built, on its own wires and clock: refuses what does not apply.
void checkEmulationOptions(const RunRequest& args, const PreparedRun& run, const ModuleProgramSetup& setup) {
  const OptionStyle style = args.style;
  const auto named = [style](const std::string& flag) { return spelled(flag, style); };
  const std::string flag = named("--emulate-modules");
  requireModuleEmulation(flag);
  if (args.program || args.firmware)
    throw Error(flag + " runs the module firmware on emulated MCUs; it does not take " + named("--program"));
  checkFirmwareProtocol(flag, setup.protocol, style);
  if (!firmwareRunsGaitModel(setup.gaitModel->name()))
    throw Error(flag + ": the module firmware runs the " + kFirmwareGaitModelsText + " gait model, not " +
                setup.gaitModel->name());
  if (run.scenario)
    for (const ScenarioEvent& e : run.scenario->events)
      if (e.kind == ScenarioEventKind::Loss)
        throw Error({run.scenario->sourceFile, e.line},
                    "a loss event: with " + flag + " the links are the modules' own wires (detach cuts them)");
  const TransportSettings& t = args.transport;
  if (t.loss != 0 || t.duplicate != 0 || t.latencyMs != 0 || t.randomPhase || t.threads)
    throw Error(flag + ": the links are the modules' own UART wires, so " + named("--loss") + ", " +
                named("--duplicate") + ", " + named("--latency-ms") + ", " + named("--random-phase") + " and " +
                named("--threads") + " do not apply (" + named("--drift-ppm") + " sets each module's resonator error)");
  if (args.imuNoise != 0)
    throw Error(flag + ": " + named("--imu-noise") +
                " does not apply (each module's orientation is written into its EEPROM)");
  if (args.commPeriod != EmulatedModules::kCommunicationPeriod)
    throw Error(flag + ": the module firmware communicates every " +
                formatNumber(EmulatedModules::kCommunicationPeriod * 1000) + " ms (every fifth servo frame), so " +
                named("--comm-period") + " " + formatNumber(args.commPeriod) + " does not apply");
}

// One emulated ATmega2560 per module, running the module firmware built with the run's gait tables.
void useEmulatedModules(const RunRequest& args, const ModuleProgramSetup& setup, PreparedRun& run) {
  checkEmulationOptions(args, run, setup);
  auto folder = std::make_shared<const TemporaryFolder>("hormodular-emulated");
  auto build = std::make_shared<ModuleFirmwareBuild>(
      buildModuleFirmware(*setup.gaits, *setup.gaitModel, run.gaitSource.empty() ? "(no gait folder)" : run.gaitSource,
                          folder->path() / "module.hex", folder->path() / "module.elf", *setup.defaultRule));
  build->folder = folder;
  const RobotDescription& robot = *run.loaded.robot;
  const auto emulated = emulatedModulesSetup(robot, build->elf, args.transport.driftPpm, args.seed, setup.defaultGait);
  run.description = std::to_string(robot.moduleCount()) + " emulated ATmega2560s running the module firmware";
  run.moduleProgram = "emulated";
  run.makeController = [robotPtr = run.loaded.robot, emulated, build]() -> std::unique_ptr<RobotController> {
    return std::make_unique<EmulatedModulesController>(robotPtr, emulated, build);
  };
}

// The hormone controller: the protocol found by a dry run, the gait tables for it, the program.
void useHormoneController(const RunRequest& args, Diagnostics* notes, PreparedRun& run) {
  const RobotDescription& robot = *run.loaded.robot;
  const auto sources = gaitSources(args, robot);
  const Protocol protocol = hormoneProtocol(args, sources, run);
  if (isRuleSpec(args.gaitModel)) checkRuleProtocol(args.gaitModel, protocol, args.style);
  const TransportSettings transport = hormoneTransport(args, protocol, run);
  ModuleProgramSetup drySetup{protocol, nullptr};
  drySetup.program = args.firmware ? firmwareProgramFor(protocol, nullptr, args.style) : args.program;
  run.outcome = runProtocolDry(run.loaded.robot, drySetup);
  if (!args.program) checkProtocolAgrees(*run.outcome, robot);  // a program of your own may do as it likes
  const auto gaits = hormoneGaitTables(args, sources, protocol, notes, run);
  run.gaits = gaits;
  const ModuleProgramSetup setup = hormoneProgram(args, protocol, gaits, run);
  run.makeController = [robotPtr = run.loaded.robot, setup, transport] {
    return std::make_unique<HormoneController>(robotPtr, setup, transport);
  };
  if (args.emulateModules) useEmulatedModules(args, setup, run);
}

}  // namespace

PreparedRun prepareRun(const RunRequest& args, Diagnostics* notes) {
  PreparedRun run;
  run.style = args.style;
  loadRunInputs(args, notes, run);
  checkWhatDrivesTheJoints(args);
  if (!args.fitness.empty()) run.fitness = parseFitness(args.fitness, spelled("--fitness", args.style));
  options::waypointRadius().check(args.waypointRadius, args.style);
  run.waypointRadius = args.waypointRadius;
  if (!args.waypoints.empty() && args.route)
    throw Error(spelled("--waypoints", args.style) + ": give a route file or a list, not both");
  if (args.route) checkRoute(*args.route, spelled("--waypoints", args.style));
  run.waypoints = args.route               ? *args.route
                  : args.waypoints.empty() ? std::vector<Waypoint>{}
                                           : readWaypoints(args.waypoints);
  if (args.controller) {
    run.description = "a controller of your own";
    run.ownController = true;
    run.makeController = args.controller;
  } else if (args.openLoop) {
    useOpenLoopGait(args, notes, run);
  } else {
    useHormoneController(args, notes, run);
  }
  run.controller = run.makeController();
  run.hormones = dynamic_cast<HormoneController*>(run.controller.get());
  run.emulated = dynamic_cast<EmulatedModulesController*>(run.controller.get());
  run.scenarioTarget = dynamic_cast<ScenarioTarget*>(run.controller.get());
  return run;
}

bool PreparedRun::configurationHasGait() const {
  return !outcome || (gaitModel && ruleOf(*gaitModel)) ||
         (outcome->configuration && gaits && gaits->tables.count(*outcome->configuration));
}

std::string PreparedRun::unrecognisedMessage() const {
  if (!outcome) return {};
  if (moduleProgram == "own")  // its joints are its own: no gait table, no head, no holding still
    return outcome->configuration ? ""
                                  : "configuration not recognised: no module of your program reported one (a "
                                    "\"configuration\" in what status() returns)";
  if (outcome->configuration && style == OptionStyle::Python) {
    if (configurationHasGait()) return {};
    const std::string& file = loaded.robot->sourceFile();
    const bool fromFile = std::filesystem::is_regular_file(file);
    return "configuration " + signatureText(*outcome->configuration) + " (" + loaded.robot->name() + ", " +
           std::to_string(loaded.robot->moduleCount()) + " modules) has no gait table (" +
           (gaits && !gaitSource.starts_with("no gait folder") ? gaitSource
                                                               : "no gait folder: gaits= or the robot file's "
                                                                 "<gaitTableFolder>") +
           ")" +
           (defaultGait ? ": the modules ran the default gait (the shipped rule, each module its own parameters; "
                          "default_gait=False holds them still)"
                        : ": the modules held still") +
           ". Evolve a gait with hormodular.evolve(" + (fromFile ? "\"" + file + "\"" : "FILE") + ", DIR)" +
           (fromFile ? "" : " (a robot made in code: write robot.to_xml() to FILE first)") +
           ", then simulate with gaits=DIR.";
  }
  if (outcome->configuration) {
    if (configurationHasGait()) return {};
    return "configuration " + signatureText(*outcome->configuration) + " (" + loaded.robot->name() + ", " +
           std::to_string(loaded.robot->moduleCount()) + " modules) has no gait table (" + gaitSource + ")" +
           (defaultGait ? ": the modules ran the default gait (the shipped rule, each module its own parameters; "
                          "--no-default-gait holds them still)"
                        : ": the modules held still") +
           ". Evolve a gait with `hormodular evolve " + loaded.robot->sourceFile() +
           " --protocol tree --out DIR`, then run with --gaits DIR.";
  }
  if (!outcome->headModule)
    return "configuration not recognised: no module heard Leg hormones on all of its connectors (every module of a "
           "two-module robot is a leg), so no head named the configuration. The modules held still.";
  return "configuration not recognised: the head (module " + std::to_string(outcome->headModule.value_or(-1)) +
         ") heard Leg hormones from " + std::to_string(outcome->unrecognisedLegCount.value_or(0)) +
         " limb(s); the protocol knows 2 (MultiDof-11-2), 3 (MultiDof-7-tripod) and 4 (MultiDof-9-quad). "
         "The modules held still.";
}

std::vector<std::array<float, 4>> roleColours(const HormoneController& controller) {
  std::vector<std::array<float, 4>> colours;
  const auto statuses = controller.statuses();
  for (size_t i = 0; i < statuses.size(); ++i)
    colours.push_back(
        roleColour(statuses[i].parameters && !controller.failed(i) ? roleName(statuses[i].role) : "unknown"));
  return colours;
}

std::vector<std::array<float, 4>> PreparedRun::moduleColours() const {
  return hormones ? roleColours(*hormones) : std::vector<std::array<float, 4>>{};
}

std::string transportText(const TransportSettings& t) {
  if (!t.concurrent()) return "ideal (lock-step)";
  std::ostringstream out;
  out << "concurrent: loss " << formatNumber(100 * t.loss) << " %, duplicates " << formatNumber(100 * t.duplicate)
      << " %, latency " << formatNumber(t.latencyMs) << " ms, drift up to " << formatNumber(t.driftPpm) << " ppm, "
      << (t.randomPhase ? "random" : "equal") << " phases, seed " << t.seed;
  return out.str();
}

std::string formatOptional(const std::optional<long>& v) {
  return v ? std::to_string(*v) : "-";
}

void printModuleTable(const HormoneController& controller, std::ostream& out) {
  const bool tree = controller.protocol().usesIndex();  // keys up to 2^48
  const int keyWidth = tree ? 17 : 8;
  out << std::left << std::setw(8) << "module" << std::setw(10) << "local ID" << std::setw(10) << "role"
      << std::setw(20) << "configuration" << std::setw(keyWidth) << "key" << std::setw(20) << "parameters at step"
      << "gait\n";
  for (size_t i = 0; i < controller.moduleCount(); ++i) {
    const ModuleStatus m = controller.status(i);
    out << std::left << std::setw(8) << i << std::setw(10) << (m.localId ? std::to_string(m.localId->value()) : "-")
        << std::setw(10) << roleName(m.role) << std::setw(20)
        << (m.configuration ? configurationText(controller.protocol(), *m.configuration) : "-") << std::setw(keyWidth)
        << (m.key ? std::to_string(*m.key) : "-") << std::setw(20) << formatOptional(m.discoveredStep)
        << gaitOriginName(m.gait) << "\n";
  }
}

}  // namespace hormodular::app
