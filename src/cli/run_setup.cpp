// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/run_setup.hpp"

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/viz/render.hpp"

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>

namespace hormodular::cli {

NumberRule runTimeRule() { return NumberRule::positive(1e6, " s"); }

void RunCli::addTo(CLI::App* app, double defaultTime, bool robotRequired) {
  time = defaultTime;
  auto* robotOption = app->add_option("robot", robot, "Robot file (XML)");
  if (robotRequired) robotOption->required();
  app->add_flag("--open-loop", openLoop, "Drive each module's oscillator from --params by module index");
  app->add_option("--params", params, "Genotype file: one \"A O Phi\" line per module, then f (optional with --frequency)")
      ->check(CLI::ExistingFile);
  addNumberOption(app, "--frequency", frequency, frequencyRule(),
                  "Gait frequency for --params, Hz: for the seed's files of \"A O Phi\" rows only, or to override f");
  app->add_option("--gaits", gaits, "Gait folder: T<configuration>.txt + frequencies.txt (thesis), or index.txt (tree)")
      ->check(CLI::ExistingDirectory);
  app->add_option("--protocol", protocol, "Hormone protocol: thesis or tree (default: what the gait folder was made for)");
  addNumberOption(app, "--imu-noise", imuNoise, NumberRule::between(0, 180, " degrees"),
                  "Simulated IMU error, degrees (each reading turned by up to this much; default 0)");
  addNumberOption(app, "--seed", seed, NumberRule::wholeBetween(0, 4294967295.0),
                  "Seed of the simulated IMU noise (default 1)");
  addNumberOption(app, "--time", time, runTimeRule(), "Simulated seconds (default " + CLI::detail::to_string(defaultTime) + ")");
  addNumberOption(app, "--comm-period", commPeriod, NumberRule::positive(3600, " s"),
                  "t_comm: hormone communication period, s (default 0.1)");
  addNumberOption(app, "--control-period", controlPeriod, NumberRule::positive(1, " s"),
                  "t_step: oscillator update period, s (default: --dt)");
  sim.addTo(app);
}

namespace {

struct GaitSource {
  std::filesystem::path folder;
  std::vector<std::filesystem::path> frequencyTables;
};

// Where the gait tables come from: --gaits DIR, else the robot file's <gaitTableFolder>. The
// frequencies: DIR/frequencies.txt, else the robot file's <frequencyTable> (which names it, any name).
std::optional<GaitSource> gaitSource(const RunCli& args, const RobotDescription& robot) {
  if (!args.gaits.empty()) return GaitSource{args.gaits, frequencyTablesFor(args.gaits, robot)};
  if (robot.gaitTableFolder())
    return GaitSource{*robot.gaitTableFolder(),
                      {robot.frequencyTable().value_or(frequencyTablePath(*robot.gaitTableFolder()))}};
  return std::nullopt;
}

}  // namespace

std::vector<std::filesystem::path> frequencyTablesFor(const std::filesystem::path& gaits, const RobotDescription& robot) {
  std::vector<std::filesystem::path> tables{frequencyTablePath(gaits)};
  if (robot.frequencyTable()) tables.push_back(*robot.frequencyTable());
  return tables;
}

Protocol chooseProtocol(const std::string& option, const std::optional<std::filesystem::path>& gaitFolder) {
  if (!option.empty()) {
    const auto protocol = parseProtocol(option);
    if (!protocol) throw Error("--protocol: \"" + option + "\" is not a protocol (thesis or tree)");
    return *protocol;
  }
  return gaitFolder && std::filesystem::is_directory(*gaitFolder) ? gaitFolderProtocol(*gaitFolder) : Protocol::Tree;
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
  if (!args.gaits.empty()) addFolderFiles(args.gaits, &run.inputs);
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
    const int modules = run.loaded.robot->moduleCount();
    const Genotype genotype = args.paramsText.empty()
                                  ? readGenotype(args.params, modules, notes, true, args.frequency)
                                  : parseGenotype(args.paramsText, "genotype", modules, notes, true, args.frequency);
    run.gaitFrequency = genotype.frequency;
    run.description = "open-loop gait from " + (args.paramsText.empty() ? args.params : std::string("a genotype array"));
    run.makeController = [genotype] { return std::make_unique<OpenLoopController>(genotype); };
  } else {
    const RobotDescription& robot = *run.loaded.robot;
    const auto source = gaitSource(args, robot);
    const Protocol protocol = chooseProtocol(args.protocol, source ? std::optional(source->folder) : std::nullopt);
    run.outcome = runProtocolDry(run.loaded.robot, ModuleProgramSetup{protocol, nullptr});
    auto gaits = std::make_shared<GaitLibrary>();
    gaits->protocol = protocol;
    if (!source && protocol == Protocol::Tree) {
      run.gaitSource = "no gait folder (--gaits DIR or <gaitTableFolder>)";
    } else if (run.outcome->configuration) {
      if (!source)
        throw Error({robot.sourceFile(), 0},
                    "no gait tables: give --gaits DIR, or <gaitTableFolder> in the robot file (or use --open-loop --params)");
      *gaits = readGaitLibrary(source->folder, source->frequencyTables, notes);
      run.gaitSource = source->folder.string();
      checkGaitLibraryCovers(*run.outcome, *gaits, run.gaitSource);
      run.gaitFrequency = gaits->frequencies.find(*run.outcome->configuration).value_or(0);
    }
    run.gaits = gaits;
    run.description = "hormone controller";
    const RobotPtr robotPtr = run.loaded.robot;
    run.makeController = [robotPtr, gaits, protocol] {
      return std::make_unique<HormoneController>(robotPtr, ModuleProgramSetup{protocol, gaits});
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
           ": the modules held still. Evolve one with `hormodular evolve " + loaded.robot->sourceFile() +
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
  for (const auto& m : controller.statuses()) colours.push_back(roleColour(m.discoveredStep ? roleName(m.role) : "unknown"));
  return colours;
}

std::vector<std::array<float, 4>> PreparedRun::moduleColours() const {
  return hormones ? roleColours(*hormones) : std::vector<std::array<float, 4>>{};
}

std::string formatOptional(const std::optional<long>& v) { return v ? std::to_string(*v) : "-"; }

void printModuleTable(const HormoneController& controller, std::ostream& out) {
  const bool tree = controller.protocol() == Protocol::Tree;
  const int keyWidth = tree ? 17 : 8;
  out << std::left << std::setw(8) << "module" << std::setw(10) << "local ID" << std::setw(10) << "role"
      << std::setw(20) << "configuration" << std::setw(keyWidth) << "key" << "parameters at step\n";
  for (size_t i = 0; i < controller.moduleCount(); ++i) {
    const ModuleStatus m = controller.status(i);
    out << std::left << std::setw(8) << i << std::setw(10) << (m.localId ? std::to_string(m.localId->value()) : "-")
        << std::setw(10) << roleName(m.role) << std::setw(20)
        << (m.configuration ? configurationText(controller.protocol(), *m.configuration) : "-") << std::setw(keyWidth)
        << (m.key ? std::to_string(*m.key) : "-") << formatOptional(m.discoveredStep) << "\n";
  }
}

}  // namespace hormodular::cli
