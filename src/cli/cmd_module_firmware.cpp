// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular module-firmware`: the module firmware (firmware/module/) with a gait folder's tables
// compiled into its flash: as C (-o FILE.c), or built by avr-gcc for the module's ATmega2560
// (-o FILE.hex, and --elf FILE for the emulator or a debugger).
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/run_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/firmware_program.hpp"
#include "hormodular/hormones/gait_library.hpp"

namespace hormodular::cli {

namespace {

constexpr std::size_t kFlashBytes = 262144;  // ATmega2560
constexpr std::size_t kRamBytes = 8192;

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

// The firmware's C sources: installed beside the binary's share/, or in the source tree it was built from.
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

std::string thousands(std::size_t n) {
  std::string digits = std::to_string(n);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<size_t>(i), ",");
  return digits;
}

struct Args {
  std::string gaits, output, elf, gaitModel;
};

void moduleFirmware(const Args& args) {
  const bool hex = args.output.ends_with(".hex");
  if (!hex && !args.output.ends_with(".c"))
    throw Error("-o: " + args.output +
                ": give FILE.c (the gait tables as C) or FILE.hex (the firmware, built by avr-gcc)");
  if (!args.elf.empty() && !hex) throw Error("--elf: the ELF is built with the firmware (-o FILE.hex)");
  Diagnostics notes;
  const GaitLibrary library = readGaitLibrary(args.gaits, {}, &notes);
  printDiagnostics(notes);
  const GaitModels models;
  const GaitModelPtr model = chooseGaitModel(args.gaitModel, library);
  const std::string source = firmwareGaitSource(library, *model, args.gaits);
  std::vector<std::filesystem::path> inputs;
  addFolderFiles(args.gaits, &inputs);
  OutputFile output(args.output);
  refuseOutputOverInput(output.target(), inputs);
  std::optional<OutputFile> elfOutput;
  if (!args.elf.empty()) {
    elfOutput.emplace(args.elf);
    refuseOutputOverInput(elfOutput->target(), inputs);
  }
  if (!hex) {
    output.write(source);
    std::cout << "wrote " << args.output << " (the gait tables of " << args.gaits << ", " << model->name() << ")\n";
    return;
  }
  for (const char* tool : {"avr-gcc", "avr-objcopy", "avr-size"})
    if (!onPath(tool))
      throw Error(
          std::string("module-firmware: ") + tool +
          " not found (apt-get install gcc-avr avr-libc binutils-avr; or write the tables as C with -o FILE.c)");
  const std::filesystem::path sources = firmwareSources();
  std::string pattern = (std::filesystem::temp_directory_path() / "hormodular-module-XXXXXX").string();
  if (!::mkdtemp(pattern.data())) throw Error("module-firmware: cannot make a temporary folder");
  const std::filesystem::path work = pattern;
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);  // the folder this call made, and only it
    }
  } cleanup{work};
  writeFileAtomically(work / "module_gaits.c", source);
  const std::string elf = (work / "module.elf").string();
  const auto compiled = runProgram({"avr-gcc", "-mmcu=atmega2560", "-DF_CPU=16000000UL", "-Os", "-std=gnu11", "-Wall",
                                    "-Wextra", "-Werror", "-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections",
                                    "-I" + (sources / "module").string(), "-o", elf,
                                    (sources / "module/avr_main.c").string(), (sources / "module/module.c").string(),
                                    (sources / "module/frame.c").string(), (work / "module_gaits.c").string(), "-lm"});
  if (compiled.first != 0) {
    if (compiled.second.find("overflowed") != std::string::npos ||
        compiled.second.find("will not fit") != std::string::npos)
      throw Error({args.gaits, 0}, "the firmware with these gait tables does not fit the ATmega2560's " +
                                       thousands(kFlashBytes) + " bytes of flash:\n" + compiled.second);
    throw Error("module-firmware: avr-gcc failed:\n" + compiled.second);
  }
  const auto copied = runProgram({"avr-objcopy", "-O", "ihex", "-R", ".eeprom", elf, output.temporaryPath().string()});
  if (copied.first != 0) throw Error("module-firmware: avr-objcopy failed:\n" + copied.second);
  const auto sized = runProgram({"avr-size", "-A", elf});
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
  output.commit();
  if (elfOutput) {
    std::filesystem::copy_file(elf, elfOutput->temporaryPath(), std::filesystem::copy_options::overwrite_existing);
    elfOutput->commit();
  }
  const std::size_t tables = library.tables.size() * kFirmwareConfigurationBytes;
  std::size_t entries = 0;
  for (const auto& [signature, table] : library.tables) entries += table.rows().size();
  const auto percent = [](std::size_t part, std::size_t whole) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << 100.0 * static_cast<double>(part) / static_cast<double>(whole) << " %";
    return s.str();
  };
  std::cout << "wrote " << args.output << (elfOutput ? " and " + args.elf : "")
            << ": the module firmware for the ATmega2560 (16 MHz), " << model->name() << ", the gait tables of "
            << args.gaits << "\n"
            << "  flash  " << thousands(text + data) << " of " << thousands(kFlashBytes) << " bytes ("
            << percent(text + data, kFlashBytes) << "), of which gait tables "
            << thousands(tables + entries * kFirmwareEntryBytes) << " (" << library.tables.size() << " configurations, "
            << entries << " modules)\n"
            << "  RAM    " << thousands(data + bss) << " of " << thousands(kRamBytes) << " bytes ("
            << percent(data + bss, kRamBytes) << ") before the stack\n"
            << "  flash it: avrdude -p m2560 -c wiring -P /dev/ttyACM0 -b 115200 -D -U flash:w:" << args.output
            << ":i\n";
}

}  // namespace

void registerModuleFirmwareCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "module-firmware",
      "Build the module firmware (one ATmega2560 per module) with a gait folder's tables in its flash");
  auto args = std::make_shared<Args>();
  sub->add_option("--gaits", args->gaits, "Tree-protocol gait folder whose tables go into flash")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option(
         "-o,--output", args->output,
         "FILE.hex: the firmware, built with avr-gcc (flash it with avrdude); FILE.c: only the gait tables as C")
      ->required();
  sub->add_option("--elf", args->elf, "Also write the firmware's ELF (for simavr or a debugger)");
  sub->add_option("--gait-model", args->gaitModel, "sinusoid or cpg (default: what the gait folder records)");
  sub->callback([args] { moduleFirmware(*args); });
}

}  // namespace hormodular::cli
