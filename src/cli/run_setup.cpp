// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/run_setup.hpp"

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/sim/render.hpp"

#include <iomanip>
#include <iostream>

namespace hormodular::cli {

NumberRule runTimeRule() { return NumberRule::positive(1e6, " s"); }

void RunCli::addTo(CLI::App* app, double defaultTime, bool robotRequired) {
  time = defaultTime;
  auto* robotOption = app->add_option("robot", robot, "Robot file (XML)");
  if (robotRequired) robotOption->required();
  app->add_flag("--open-loop", openLoop, "Drive each module's oscillator from --params by module index");
  app->add_option("--params", params, "Genotype file: one \"A O Phi\" line per module, then f")->check(CLI::ExistingFile);
  app->add_option("--gaits", gaits, "Gait table folder (T<configuration>.txt, frequencies.txt)")->check(CLI::ExistingDirectory);
  addNumberOption(app, "--time", time, runTimeRule(), "Simulated seconds (default " + CLI::detail::to_string(defaultTime) + ")");
  addNumberOption(app, "--comm-period", commPeriod, NumberRule::positive(3600, " s"),
                  "t_comm: hormone communication period, s (default 0.1)");
  addNumberOption(app, "--control-period", controlPeriod, NumberRule::positive(1, " s"),
                  "t_step: oscillator update period, s (default: --dt)");
  sim.addTo(app);
}

namespace {

// Where the gait tables come from: --gaits DIR, else the robot file's <gaitTableFolder>/<frequencyTable>.
GaitLibrary loadGaits(const RunCli& args, const RobotDescription& robot, std::string* source) {
  Diagnostics notes;
  GaitLibrary library;
  if (!args.gaits.empty()) {
    *source = args.gaits;
    library = readGaitLibrary(args.gaits, std::nullopt, &notes);
  } else if (robot.gaitTableFolder()) {
    *source = robot.gaitTableFolder()->string();
    library = readGaitLibrary(*robot.gaitTableFolder(), robot.frequencyTable(), &notes);
  } else {
    throw Error({robot.sourceFile(), 0},
                "no gait tables: give --gaits DIR, or <gaitTableFolder> in the robot file (or use --open-loop --params)");
  }
  printDiagnostics(notes);
  return library;
}

}  // namespace

namespace {
void addFolderFiles(const std::filesystem::path& folder, std::vector<std::filesystem::path>* files) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file()) files->push_back(entry.path());
}
}  // namespace

void refuseOutputOverInput(const PreparedRun& run, const std::string& output) {
  if (!output.empty()) hormodular::refuseOutputOverInput(output, run.inputs);
}

PreparedRun prepareRun(const RunCli& args) {
  PreparedRun run;
  run.inputs = {args.robot, args.params, args.sim.settingsFile};
  if (!args.gaits.empty()) addFolderFiles(args.gaits, &run.inputs);
  run.loaded = loadRobotFile(args.robot);
  printDiagnostics(run.loaded.notes);
  if (const auto& folder = run.loaded.robot->gaitTableFolder()) addFolderFiles(*folder, &run.inputs);
  if (const auto& frequencies = run.loaded.robot->frequencyTable()) run.inputs.push_back(*frequencies);
  run.settings = args.sim.resolve();
  if (!(args.time > 0)) throw Error("--time must be positive, got " + formatNumber(args.time));
  if (!args.openLoop && !args.params.empty()) throw Error("--params needs --open-loop");
  run.options.duration = args.time;
  run.options.controlPeriod = args.controlPeriod.value_or(run.settings.timestep);
  run.options.communicationPeriod = args.commPeriod;

  if (args.openLoop) {
    if (args.params.empty()) throw Error("--open-loop needs --params GENOTYPE (one \"A O Phi\" line per module, then f)");
    Diagnostics notes;
    const Genotype genotype = readGenotype(args.params, run.loaded.robot->moduleCount(), &notes);
    printDiagnostics(notes);
    run.gaitFrequency = genotype.frequency;
    run.description = "open-loop gait from " + args.params;
    run.makeController = [genotype] { return std::make_unique<OpenLoopController>(genotype); };
  } else {
    run.outcome = runProtocolDry(run.loaded.robot);
    auto gaits = std::make_shared<GaitLibrary>();
    if (run.outcome->configurationId) {
      std::string source;
      *gaits = loadGaits(args, *run.loaded.robot, &source);
      checkGaitLibraryCovers(*run.outcome, *gaits, source);
      run.gaitFrequency = gaits->frequencies.find(*run.outcome->configurationId).value_or(0);
    }
    run.description = "hormone controller";
    const RobotPtr robot = run.loaded.robot;
    run.makeController = [robot, gaits] { return std::make_unique<HormoneController>(robot, gaits); };
  }
  run.controller = run.makeController();
  run.hormones = dynamic_cast<HormoneController*>(run.controller.get());
  return run;
}

std::string PreparedRun::unrecognisedMessage() const {
  if (!outcome || outcome->configurationId) return {};
  return "configuration not recognised: the head (module " + std::to_string(outcome->headModule.value_or(-1)) +
         ") heard Leg hormones from " + std::to_string(outcome->unrecognisedLegCount.value_or(0)) +
         " limb(s); the protocol knows 2 (MultiDof-11-2), 3 (MultiDof-7-tripod) and 4 (MultiDof-9-quad). "
         "The modules held still.";
}

std::vector<std::array<float, 4>> roleColours(const HormoneController& controller) {
  std::vector<std::array<float, 4>> colours;
  for (const auto& m : controller.modules())
    colours.push_back(roleColour(m.discoveredStep() ? roleName(m.role()) : "unknown"));
  return colours;
}

std::vector<std::array<float, 4>> PreparedRun::moduleColours() const {
  return hormones ? roleColours(*hormones) : std::vector<std::array<float, 4>>{};
}

namespace {
std::string formatOptional(const std::optional<long>& v) { return v ? std::to_string(*v) : "-"; }

}  // namespace

void printModuleTable(const HormoneController& controller, std::ostream& out) {
  out << std::left << std::setw(8) << "module" << std::setw(10) << "local ID" << std::setw(10) << "role"
            << std::setw(20) << "configuration" << std::setw(8) << "key" << "parameters at step\n";
  for (size_t i = 0; i < controller.modules().size(); ++i) {
    const auto& m = controller.modules()[i];
    out << std::left << std::setw(8) << i << std::setw(10)
              << (m.localId() ? std::to_string(m.localId()->value()) : "-") << std::setw(10) << roleName(m.role())
              << std::setw(20) << (m.configurationId() ? protocol::configurationName(*m.configurationId()) : "-")
              << std::setw(8) << (m.key() ? std::to_string(*m.key()) : "-") << formatOptional(m.discoveredStep())
              << "\n";
  }
}

}  // namespace hormodular::cli
