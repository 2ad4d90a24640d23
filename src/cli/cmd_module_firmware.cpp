// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular module-firmware`: the module firmware (firmware/module/) with a gait folder's tables
// compiled into its flash: as C (-o FILE.c), or built by avr-gcc for the module's ATmega2560
// (-o FILE.hex, and --elf FILE for the emulator or a debugger).
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/module_emulation.hpp"
#include "cli/commands.hpp"
#include "cli/run_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/firmware_program.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::cli {

namespace {

std::string percent(std::size_t part, std::size_t whole) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100.0 * static_cast<double>(part) / static_cast<double>(whole) << " %";
  return s.str();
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
  const GaitModelPtr model = chooseGaitModel(args.gaitModel, library);
  const std::string source = firmwareGaitSource(library, *model, args.gaits);
  std::vector<std::filesystem::path> inputs;
  addFolderFiles(args.gaits, &inputs);
  OutputFile output(args.output);
  refuseOutputOverInput(output.target(), inputs);
  if (!hex) {
    output.write(source);
    std::cout << "wrote " << args.output << " (the gait tables of " << args.gaits << ", " << model->name() << ")\n";
    return;
  }
  std::optional<OutputFile> elfOutput;
  if (!args.elf.empty()) {
    elfOutput.emplace(args.elf);
    refuseOutputOverInput(elfOutput->target(), inputs);
    // Committed after the firmware, the ELF would replace it.
    std::error_code ec;
    if (std::filesystem::weakly_canonical(std::filesystem::absolute(args.elf), ec) ==
        std::filesystem::weakly_canonical(std::filesystem::absolute(args.output), ec))
      throw Error({args.elf, 0}, "--elf names the firmware file -o " + args.output +
                                     " itself; give the ELF a file of its own (FILE.elf)");
  }
  TemporaryFolder work("hormodular-module-elf");
  const auto build = buildModuleFirmware(args.gaits, args.gaitModel, output.temporaryPath(),
                                         elfOutput ? elfOutput->temporaryPath() : work.path() / "module.elf");
  output.commit();
  if (elfOutput) elfOutput->commit();
  std::cout << "wrote " << args.output << (elfOutput ? " and " + args.elf : "")
            << ": the module firmware for the ATmega2560 (16 MHz), " << model->name() << ", the gait tables of "
            << args.gaits << "\n"
            << "  flash  " << thousandsText(build.flashBytes) << " of " << thousandsText(kModuleFlashBytes)
            << " bytes (" << percent(build.flashBytes, kModuleFlashBytes) << "), of which gait tables "
            << thousandsText(build.tableBytes) << " (" << build.configurations << " configurations, " << build.entries
            << " modules), the rule " << thousandsText(build.ruleBytes) << " (" << build.ruleHidden << " hidden unit"
            << (build.ruleHidden == 1 ? "" : "s") << ")\n"
            << "  RAM    " << thousandsText(build.ramBytes) << " of " << thousandsText(kModuleRamBytes) << " bytes ("
            << percent(build.ramBytes, kModuleRamBytes) << ") before the stack\n"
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
      ->check(existingFolder());
  sub->add_option("-o,--output", args->output,
                  "FILE.hex: the firmware, built with avr-gcc (flash it with avrdude); FILE.c: only the gait "
                  "tables as C")
      ->required();
  sub->add_option("--elf", args->elf, "Also write the firmware's ELF (for simavr or a debugger)");
  sub->add_option("--gait-model", args->gaitModel,
                  "sinusoid, cpg or rule:FILE (every module runs that rule; default: what the gait folder records)");
  sub->callback([args] { moduleFirmware(*args); });
}

}  // namespace hormodular::cli
