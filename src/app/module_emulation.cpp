// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/module_emulation.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <sstream>

#include "app/run_setup.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/firmware_program.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/portable_random.hpp"
#include "hormones/hormone_frames.hpp"

namespace hormodular::app {

namespace {

// Runs a program (no shell) and returns its exit status and what it printed.
std::pair<int, std::string> runProgram(const std::vector<std::string>& argv) {
  int out[2];
  if (::pipe(out) != 0) throw Error("module-firmware: cannot make a pipe");
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("module-firmware: cannot start " + argv.front());
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(out[1], 2);
    ::close(out[0]);
    ::close(out[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(out[1]);
  std::string text;
  std::array<char, 4096> buffer;
  for (ssize_t n; (n = ::read(out[0], buffer.data(), buffer.size())) > 0;)
    text.append(buffer.data(), static_cast<size_t>(n));
  ::close(out[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, text};
}

bool onPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && ::access((std::filesystem::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

// The firmware's C sources: installed beside the binary's share/, or the source tree it was built from.
std::filesystem::path firmwareSources() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::filesystem::path> candidates;
  if (!ec) candidates.push_back(self.parent_path().parent_path() / "share/hormodular/firmware/src");
  candidates.push_back(HORMODULAR_FIRMWARE_SOURCE_DIR);
  for (const auto& dir : candidates)
    if (std::filesystem::is_regular_file(dir / "module/avr_main.c")) return dir;
  throw Error("module-firmware: the firmware sources are not installed (looked in " + candidates.front().string() +
              ")");
}

}  // namespace

ModuleFirmwareBuild buildModuleFirmware(const std::filesystem::path& gaits, const std::string& gaitModel,
                                        const std::filesystem::path& hex, const std::filesystem::path& elf) {
  Diagnostics notes;
  const GaitLibrary library = readGaitLibrary(gaits, {}, &notes);
  return buildModuleFirmware(library, *chooseGaitModel(gaitModel, library), gaits, hex, elf);
}

ModuleFirmwareBuild buildModuleFirmware(const GaitLibrary& library, const GaitModel& model,
                                        const std::filesystem::path& gaits, const std::filesystem::path& hex,
                                        const std::filesystem::path& elf, const ModuleRule& defaultRule) {
  const std::string source = firmwareGaitSource(library, model, gaits.string(), defaultRule);
  ModuleFirmwareBuild build;
  if (!ruleOf(model)) {  // a rule everywhere consults no table: the firmware carries none
    build.configurations = library.tables.size();
    for (const auto& [signature, table] : library.tables) build.entries += table.rows().size();
  }
  build.tableBytes = build.configurations * kFirmwareConfigurationBytes + build.entries * kFirmwareEntryBytes;
  const ModuleRule& rule = ruleOf(model) ? *ruleOf(model) : defaultRule;
  build.ruleHidden = rule.hidden();
  build.ruleBytes = firmwareRuleBytes(rule);
  for (const char* tool : {"avr-gcc", "avr-objcopy", "avr-size"})
    if (!onPath(tool))
      throw Error(std::string(tool) +
                  " not found: the module firmware is built with avr-gcc (apt-get install gcc-avr avr-libc "
                  "binutils-avr)");
  const std::filesystem::path sources = firmwareSources();
  const TemporaryFolder work("hormodular-module");
  const std::filesystem::path tables = work.path() / "module_gaits.c";
  writeFileAtomically(tables, source);
  const auto compiled = runProgram({"avr-gcc", "-mmcu=atmega2560", "-DF_CPU=16000000UL", "-Os", "-std=gnu11", "-Wall",
                                    "-Wextra", "-Werror", "-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections",
                                    "-I" + (sources / "module").string(), "-o", elf.string(),
                                    (sources / "module/avr_main.c").string(), (sources / "module/module.c").string(),
                                    (sources / "module/frame.c").string(), tables.string(), "-lm"});
  if (compiled.first != 0) {
    if (compiled.second.find("overflowed") != std::string::npos ||
        compiled.second.find("will not fit") != std::string::npos)
      throw Error({gaits, 0}, "the firmware with these gait tables does not fit the ATmega2560's " +
                                  thousandsText(kModuleFlashBytes) + " bytes of flash:\n" + compiled.second);
    throw Error("module-firmware: avr-gcc failed:\n" + compiled.second);
  }
  const auto copied = runProgram({"avr-objcopy", "-O", "ihex", "-R", ".eeprom", elf.string(), hex.string()});
  if (copied.first != 0) throw Error("module-firmware: avr-objcopy failed:\n" + copied.second);
  const auto sized = runProgram({"avr-size", "-A", elf.string()});
  std::size_t text = 0, data = 0, bss = 0;
  std::istringstream lines(sized.second);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string name;
    std::size_t size = 0;
    if (!(fields >> name >> size)) continue;
    if (name == ".text") text = size;
    if (name == ".data") data = size;
    if (name == ".bss") bss = size;
  }
  build.hex = hex;
  build.elf = elf;
  build.flashBytes = text + data;
  build.ramBytes = data + bss;
  return build;
}

EmulatedModulesSetup emulatedModulesSetup(const RobotDescription& robot, const std::filesystem::path& firmware,
                                          double driftPpm, std::uint64_t seed, bool defaultGait,
                                          std::span<const ImuReading> imu) {
  EmulatedModulesSetup setup;
  setup.firmware = firmware;
  setup.defaultGait = defaultGait;
  PortableRandom random(seed ^ 0x456d756c61746564ULL);  // "Emulated": its own stream
  for (const ModuleDescription& m : robot.modules()) {
    const Orientation o = imu.empty() ? m.orientation : imu[static_cast<size_t>(m.index)].orientation;
    setup.orientations.push_back({quarterTurnCode(o.roll), quarterTurnCode(o.pitch), quarterTurnCode(o.yaw)});
    const double unit = static_cast<double>(random.next() >> 11) / 9007199254740992.0;  // [0, 1)
    setup.driftPpm.push_back(driftPpm * (2 * unit - 1));
    for (const auto& c : m.connections)
      if (c && (m.index < c->module || (m.index == c->module && code(c->local) < code(c->remote))))
        setup.links.push_back({m.index, code(c->local), c->module, code(c->remote)});
  }
  return setup;
}

void requireModuleEmulation([[maybe_unused]] const std::string& named) {
#ifndef HORMODULAR_HAVE_BOARD
  throw Error(named + ": this build has no simavr (install libsimavr-dev libelf-dev and rebuild)");
#endif
}

#ifdef HORMODULAR_HAVE_BOARD
EmulatedModulesController::EmulatedModulesController(RobotPtr robot, EmulatedModulesSetup setup,
                                                     std::shared_ptr<const ModuleFirmwareBuild> firmware)
    : robot_(std::move(robot)),
      setup_(std::move(setup)),
      firmware_(std::move(firmware)),
      emulator_(std::make_unique<EmulatedModules>(setup_)),
      wiring_(*robot_),
      links_(setup_.links),
      connected_(setup_.links.size(), true) {
  const auto modules = static_cast<size_t>(robot_->moduleCount());
  last_.assign(modules, 0.0);
  frozen_.assign(modules, std::nullopt);
  limp_.assign(modules, false);
}

namespace {
bool joins(const EmulatedModulesSetup::Link& l, int module, int connector) {
  return (l.a == module && l.ca == connector) || (l.b == module && l.cb == connector);
}
}  // namespace

void EmulatedModulesController::detach(int module, Connector c) {
  wiring_.detach(module, c);
  for (size_t i = 0; i < links_.size(); ++i)
    if (connected_[i] && joins(links_[i], module, code(c))) {
      emulator_->setLinkConnected(i, false);
      connected_[i] = false;
    }
}

void EmulatedModulesController::attach(int module, Connector c, int other, Connector otherConnector, int rotation) {
  wiring_.attach(module, c, other, otherConnector, rotation);
  for (int m : wiring_.partOf(other)) {
    const Orientation& o = wiring_.orientation(m);
    emulator_->setOrientation(m, {quarterTurnCode(o.roll), quarterTurnCode(o.pitch), quarterTurnCode(o.yaw)});
  }
  for (size_t i = 0; i < links_.size(); ++i)
    if (!connected_[i] && joins(links_[i], module, code(c)) && joins(links_[i], other, code(otherConnector))) {
      emulator_->setLinkConnected(i, true);
      connected_[i] = true;
      return;
    }
  const EmulatedModulesSetup::Link link{module, code(c), other, code(otherConnector)};
  if (emulator_->addLink(link) != links_.size()) throw Error("emulated modules: the links lost count");
  links_.push_back(link);
  connected_.push_back(true);
}

void EmulatedModulesController::fail(int module, FailureMode mode, double angleDeg) {
  emulator_->halt(module);
  if (mode == FailureMode::Freeze)
    frozen_.at(static_cast<size_t>(module)) = angleDeg;
  else
    limp_.at(static_cast<size_t>(module)) = true;
}

void EmulatedModulesController::setLinkLoss(int, Connector, double) {
  throw Error("a loss event: emulated modules' links are their own wires (detach cuts them)");
}

void EmulatedModulesController::setClockPpm(int module, double ppm, double) {
  emulator_->setDriftPpm(module, ppm);
}

std::vector<ModuleStatus> EmulatedModulesController::statuses() const {
  std::vector<ModuleStatus> out;
  for (int i = 0; i < emulator_->modules(); ++i) {
    const EmulatedModuleStatus e = emulator_->status(i);
    ModuleStatus s;
    if (e.localId && *e.localId < kLocalIdCount) s.localId = LocalId::fromValue(*e.localId);
    if (s.localId)
      s.role = e.root                  ? ModuleRole::Head
               : e.usedConnectors == 1 ? ModuleRole::Leg
               : e.usedConnectors >= 3 ? ModuleRole::Shoulder
                                       : ModuleRole::Limb;
    s.configuration = e.signature;
    s.key = e.key;
    s.discoveredStep = e.discoveredStep;
    s.isHead = e.root;
    s.gait = e.origin == EmulatedModuleStatus::kOriginTable     ? GaitOrigin::Table
             : e.origin == EmulatedModuleStatus::kOriginDefault ? GaitOrigin::Default
             : e.origin == EmulatedModuleStatus::kOriginRule    ? GaitOrigin::Rule
                                                                : GaitOrigin::None;
    if (e.running) s.parameters = OscillatorParams{e.amplitude, e.offset, e.phaseDeg};
    out.push_back(s);
  }
  return out;
}

void EmulatedModulesController::jointTargets(const ControlTick& tick, const RobotSensors&, std::span<double> degrees) {
  const auto start = std::chrono::steady_clock::now();
  emulator_->advanceTo(tick.time);
  wall_ += std::chrono::steady_clock::now() - start;
  for (size_t i = 0; i < degrees.size() && i < last_.size(); ++i) {
    if (frozen_[i]) {
      degrees[i] = *frozen_[i];
      continue;
    }
    if (const auto target = emulator_->jointTargetDeg(static_cast<int>(i)); target && !limp_[i]) last_[i] = *target;
    degrees[i] = last_[i];  // no pulse: the servo holds where it was
  }
}
#else
EmulatedModulesController::EmulatedModulesController(RobotPtr robot, EmulatedModulesSetup setup,
                                                     std::shared_ptr<const ModuleFirmwareBuild> firmware)
    : robot_(std::move(robot)), setup_(std::move(setup)), firmware_(std::move(firmware)), wiring_(*robot_) {
  requireModuleEmulation("emulated modules");
}
void EmulatedModulesController::jointTargets(const ControlTick&, const RobotSensors&, std::span<double>) {}
void EmulatedModulesController::detach(int, Connector) {}
void EmulatedModulesController::attach(int, Connector, int, Connector, int) {}
void EmulatedModulesController::fail(int, FailureMode, double) {}
void EmulatedModulesController::setLinkLoss(int, Connector, double) {}
void EmulatedModulesController::setClockPpm(int, double, double) {}
std::vector<ModuleStatus> EmulatedModulesController::statuses() const {
  return {};
}
#endif

}  // namespace hormodular::app
