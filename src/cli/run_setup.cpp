// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/run_setup.hpp"

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::cli {

NumberRule runTimeRule() {
  return NumberRule::positive(1e6, " s");
}

void RunCli::addTo(CLI::App* app, double defaultTime, bool robotRequired) {
  time = defaultTime;
  auto* robotOption = app->add_option("robot", robot, "Robot file (XML)");
  if (robotRequired) robotOption->required();
  app->add_flag("--open-loop", openLoop, "Drive each module's oscillator from --params by module index");
  app->add_option("--params", params,
                  "Genotype file: one \"A O Phi\" line per module, then f (optional with --frequency)")
      ->check(CLI::ExistingFile);
  addNumberOption(app, "--frequency", frequency, frequencyRule(),
                  "Gait frequency for --params, Hz: for the seed's files of \"A O Phi\" rows only, or to override f");
  app->add_option("--gaits", gaits,
                  "Gait folder: T<configuration>.txt + frequencies.txt (thesis), or index.txt (tree); may be given "
                  "several times (their configurations are merged)")
      ->check(CLI::ExistingDirectory)
      ->allow_extra_args(false);
  app->add_option("--protocol", protocol,
                  "Hormone protocol: thesis or tree (default: what the gait folder was made for)");
  app->add_option("--gait-model", gaitModel,
                  "Gait model: sinusoid or cpg (coupled oscillators; default: what the gait folder records, else "
                  "sinusoid)");
  app->add_flag("--no-default-gait", noDefaultGait,
                "Tree protocol: a configuration with no gait table holds still (default: it runs the default gait)");
  addNumberOption(app, "--imu-noise", imuNoise, NumberRule::between(0, 180, " degrees"),
                  "Simulated IMU error, degrees (each reading turned by up to this much; default 0)");
  addNumberOption(app, "--seed", seed, NumberRule::wholeBetween(0, 4294967295.0),
                  "Seed of the simulated IMU noise (default 1)");
  addNumberOption(app, "--time", time, runTimeRule(),
                  "Simulated seconds (default " + CLI::detail::to_string(defaultTime) + ")");
  addNumberOption(app, "--comm-period", commPeriod, NumberRule::positive(3600, " s"),
                  "t_comm: hormone communication period, s (default 0.1)");
  addNumberOption(app, "--control-period", controlPeriod, NumberRule::positive(1, " s"),
                  "t_step: oscillator update period, s (default: --dt)");
  sim.addTo(app);
}

void RunCli::addSimulateOptionsTo(CLI::App* app) {
  app->add_option("--scenario", scenario,
                  "Timed events (detach, attach, fail, loss, clock; README \"Scenarios\"); tree protocol")
      ->check(CLI::ExistingFile);
  addTransportOptions(app, transport);
  app->add_flag("--threads", transport.threads,
                "Run every module program on its own thread (lock-step; the same results as one thread)");
}

namespace {

struct GaitSource {
  std::filesystem::path folder;
  std::vector<std::filesystem::path> frequencyTables;
};

// Where the gait tables come from: --gaits DIR (each of them), else the robot file's
// <gaitTableFolder>. The frequencies: DIR/frequencies.txt, else the robot file's <frequencyTable>
// (which names it, any name).
std::vector<GaitSource> gaitSources(const RunCli& args, const RobotDescription& robot) {
  std::vector<GaitSource> sources;
  for (const auto& folder : args.gaits) sources.push_back({folder, frequencyTablesFor(folder, robot)});
  if (sources.empty() && robot.gaitTableFolder())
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

GaitModelPtr chooseGaitModel(const std::string& option, const GaitLibrary& gaits) {
  const GaitModels models;
  if (option.empty()) return models.find(gaits.gaitModel);
  if (!models.contains(option))
    throw Error("--gait-model: \"" + option + "\" is not a gait model (" + models.namesText() + ")");
  checkGaitModelRuns(gaits, *models.find(option), "--gait-model " + option);
  return models.find(option);
}

Protocol chooseProtocol(const std::string& option, const std::optional<std::filesystem::path>& gaitFolder) {
  if (!option.empty()) {
    const auto protocol = parseProtocol(option);
    if (!protocol) throw Error("--protocol: \"" + option + "\" is not a protocol (" + protocolNamesText() + ")");
    return *protocol;
  }
  return gaitFolder && std::filesystem::is_directory(*gaitFolder) ? gaitFolderProtocol(*gaitFolder) : Protocol::tree();
}

namespace {
void addFolderFiles(const std::filesystem::path& folder, std::vector<std::filesystem::path>* files) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file()) files->push_back(entry.path());
}
}  // namespace

GlBackend glBackendFromEnvironment() {
  const char* name = std::getenv("HORMODULAR_GL");
  const auto backend = parseGlBackend(name ? name : "");
  if (!backend) throw Error(std::string("HORMODULAR_GL=") + name + ": expected egl or osmesa");
  return *backend;
}

void refuseOutputOverInput(const PreparedRun& run, const std::string& output) {
  if (!output.empty()) hormodular::refuseOutputOverInput(output, run.inputs);
}

PreparedRun prepareRun(const RunCli& args, Diagnostics* notes) {
  PreparedRun run;
  run.inputs = {args.robot, args.params, args.sim.settingsFile};
  for (const auto& folder : args.gaits) addFolderFiles(folder, &run.inputs);
  if (!args.scenario.empty()) run.inputs.push_back(args.scenario);
  run.loaded = loadRobotFile(args.robot);
  notes->insert(notes->end(), run.loaded.notes.begin(), run.loaded.notes.end());
  if (const auto& folder = run.loaded.robot->gaitTableFolder()) addFolderFiles(*folder, &run.inputs);
  if (const auto& frequencies = run.loaded.robot->frequencyTable()) run.inputs.push_back(*frequencies);
  run.settings = args.sim.resolve();
  if (!(args.time > 0)) throw Error("--time must be positive, got " + formatNumber(args.time));
  const bool hasParams = !args.params.empty() || !args.paramsText.empty();
  if (!args.openLoop && hasParams) throw Error("--params needs --open-loop");
  if (args.frequency && !hasParams) throw Error("--frequency applies to --open-loop --params files");
  run.options.duration = args.time;
  run.options.controlPeriod = args.controlPeriod.value_or(run.settings.timestep);
  run.options.communicationPeriod = args.commPeriod;
  run.options.imu = ImuSettings{args.imuNoise, args.seed};

  if (args.openLoop) {
    if (!hasParams) throw Error("--open-loop needs --params GENOTYPE (one \"A O Phi\" line per module, then f)");
    if (!args.protocol.empty()) throw Error("--protocol applies to the hormone controller, not to --open-loop");
    if (!args.gaitModel.empty() || args.noDefaultGait)
      throw Error(
          "--gait-model and --no-default-gait apply to the hormone controller, not to --open-loop (its genotype "
          "runs as the sinusoid)");
    if (args.imuNoise != 0)
      throw Error("--imu-noise applies to the hormone controller (its modules read their IMU), not to --open-loop");
    if (!args.scenario.empty()) throw Error("--scenario applies to the hormone controller, not to --open-loop");
    if (args.transport.concurrent() || args.transport.threads)
      throw Error(
          "--loss, --duplicate, --latency-ms, --drift-ppm, --random-phase and --threads apply to the hormone "
          "controller, not to --open-loop");
    const int modules = run.loaded.robot->moduleCount();
    const Genotype genotype = args.paramsText.empty()
                                  ? readGenotype(args.params, modules, notes, true, args.frequency)
                                  : parseGenotype(args.paramsText, "genotype", modules, notes, true, args.frequency);
    run.gaitFrequency = genotype.frequency;
    run.description =
        "open-loop gait from " + (args.paramsText.empty() ? args.params : std::string("a genotype array"));
    run.makeController = [genotype] { return std::make_unique<OpenLoopController>(genotype); };
  } else {
    const RobotDescription& robot = *run.loaded.robot;
    const auto sources = gaitSources(args, robot);
    const Protocol protocol =
        chooseProtocol(args.protocol, sources.empty() ? std::nullopt : std::optional(sources.front().folder));
    if (!args.scenario.empty()) {
      run.scenario = readScenarioFile(args.scenario, robot);
      checkScenarioFitsRun(*run.scenario, run.options, "--time");
      if (!protocol.definition().supportsScenarios())
        throw Error("--scenario: the " + protocol.name() +
                    " protocol does not follow a robot that changes (--protocol tree, or a tree gait folder)");
    }
    TransportSettings transport = args.transport;
    transport.seed = args.seed;
    transport.commPeriod = args.commPeriod;
    transport.forceConcurrent = run.scenario && run.scenario->changesClocks();
    if (transport.concurrent() && transport.threads)
      throw Error(
          "--threads runs the lock-step protocol on threads: it does not combine with --loss, --duplicate, "
          "--latency-ms, --drift-ppm, --random-phase or clock events");
    if (transport.concurrent() && !protocol.definition().supportsConcurrent())
      throw Error("the concurrent transport (--loss, --latency-ms, --drift-ppm, --random-phase, clock events): the " +
                  protocol.name() + " protocol does not run on it (--protocol tree)");
    run.outcome = runProtocolDry(run.loaded.robot, ModuleProgramSetup{protocol, nullptr});
    checkProtocolAgrees(*run.outcome, robot);
    auto gaits = std::make_shared<GaitLibrary>();
    gaits->protocol = protocol;
    if (sources.empty() && protocol.usesIndex()) {
      run.gaitSource = "no gait folder: --gaits DIR or <gaitTableFolder>";
    } else if (run.outcome->configuration || run.scenario) {
      if (sources.empty())
        throw Error(
            {robot.sourceFile(), 0},
            "no gait tables: give --gaits DIR, or <gaitTableFolder> in the robot file (or use --open-loop --params)");
      for (size_t i = 0; i < sources.size(); ++i) {
        const GaitLibrary more = readGaitLibrary(sources[i].folder, sources[i].frequencyTables, notes);
        if (i == 0)
          *gaits = more;
        else
          mergeGaitLibrary(*gaits, more, sources[i].folder.string());
        run.gaitSource += (i ? ", " : "") + sources[i].folder.string();
      }
      if (run.outcome->configuration) {
        checkGaitLibraryCovers(*run.outcome, *gaits, run.gaitSource);
        run.gaitFrequency = gaits->frequencies.find(*run.outcome->configuration).value_or(0);
      }
    }
    run.gaits = gaits;
    run.description = "hormone controller";
    const RobotPtr robotPtr = run.loaded.robot;
    ModuleProgramSetup setup{protocol, gaits};
    setup.gaitModel = chooseGaitModel(args.gaitModel, *gaits);
    setup.defaultGait = !args.noDefaultGait;
    run.gaitModel = setup.gaitModel;
    run.defaultGait = setup.defaultGait;
    run.makeController = [robotPtr, setup, transport] {
      return std::make_unique<HormoneController>(robotPtr, setup, transport);
    };
  }
  run.controller = run.makeController();
  run.hormones = dynamic_cast<HormoneController*>(run.controller.get());
  return run;
}

bool PreparedRun::configurationHasGait() const {
  return !outcome || (outcome->configuration && gaits && gaits->tables.count(*outcome->configuration));
}

std::string PreparedRun::unrecognisedMessage() const {
  if (!outcome) return {};
  if (outcome->configuration) {
    if (configurationHasGait()) return {};
    return "configuration " + signatureText(*outcome->configuration) + " (" + loaded.robot->name() + ", " +
           std::to_string(loaded.robot->moduleCount()) + " modules) has no gait table (" + gaitSource + ")" +
           (defaultGait ? ": the modules ran the default gait (a travelling wave they derive themselves; "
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

void addTransportOptions(CLI::App* app, TransportSettings& transport) {
  addNumberOption(app, "--loss", transport.loss, NumberRule::between(0, 1),
                  "Concurrent mode: probability that a hormone is lost, 0..1 (default 0)");
  addNumberOption(app, "--duplicate", transport.duplicate, NumberRule::between(0, 1),
                  "Concurrent mode: probability that a hormone arrives twice, 0..1 (default 0)");
  addNumberOption(app, "--latency-ms", transport.latencyMs, NumberRule::between(0, 10000, " ms"),
                  "Concurrent mode: mean hormone latency, ms; each takes 0.5 to 1.5 times this (default 0)");
  addNumberOption(app, "--drift-ppm", transport.driftPpm, NumberRule::between(0, kMaxClockPpm, " ppm"),
                  "Concurrent mode: every module's clock runs fast or slow by up to this, ppm (default 0)");
  app->add_flag("--random-phase", transport.randomPhase,
                "Concurrent mode: every module starts its communication period at a random moment");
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

}  // namespace hormodular::cli
