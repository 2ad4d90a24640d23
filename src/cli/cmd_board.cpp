// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular board`: the real firmware on emulated ATmega328P boards behind a pseudo-terminal, so
// anyone can try `drive` without hardware.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"

#ifdef HORMODULAR_HAVE_BOARD
#include "hormodular/board/emulated_board.hpp"
#include "hormodular/numbers.hpp"
#endif

namespace hormodular::cli {

namespace {

std::atomic<bool> stopRequested{false};
void onSignal(int) {
  stopRequested = true;
}

std::filesystem::path defaultFirmwareDir() {
  // The firmware is built beside the binary: build/hormodular and build/firmware/.
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("build/firmware") : self.parent_path() / "firmware";
}

struct BoardArgs {
  int boards = 1;
  std::string firmware;
  bool pulses = false;
  double seconds = 0;
};

#ifdef HORMODULAR_HAVE_BOARD
void printPulses(const EmulatedBoards& emulated) {
  for (int b = 0; b < emulated.boards(); ++b) {
    std::cout << (b == 0 ? "board 1 (joints 0-7): " : "board 2 (joints 8-15):");
    for (double us : emulated.pulseWidthsUs(b))
      std::cout << ' ' << std::setw(6) << std::fixed << std::setprecision(1) << us;
    std::cout << " us  LED " << (emulated.led(b) ? "on" : "off") << "\n";
  }
  std::cout << std::flush;
}
#endif

void board(const BoardArgs& args) {
#ifndef HORMODULAR_HAVE_BOARD
  (void)args;
  throw Error("this build has no emulated board (install simavr libsimavr-dev libelf-dev and rebuild)");
#else
  if (args.boards != 1 && args.boards != 2) throw Error("--boards is 1 or 2");
  const std::filesystem::path dir = args.firmware.empty() ? defaultFirmwareDir() : std::filesystem::path(args.firmware);
  std::vector<std::string> elfs = {(dir / "hormodular-master.elf").string()};
  if (args.boards == 2) elfs.push_back((dir / "hormodular-slave.elf").string());
  for (const auto& elf : elfs)
    if (!std::filesystem::exists(elf))
      throw Error({elf, 0},
                  "firmware not found (it is built with avr-gcc into build/firmware/; or give --firmware DIR)");
  std::unique_ptr<EmulatedBoards> emulated;
  try {
    emulated = std::make_unique<EmulatedBoards>(elfs);
  } catch (const Error& e) {
    throw Error(std::string("cannot start the emulated board: ") + e.what());
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::cout << emulated->ptyPath() << "\n" << std::flush;
  std::cerr << "emulated board" << (args.boards == 2 ? "s (master + second board on I2C)" : "") << " ready on "
            << emulated->ptyPath() << "; the firmware boots when a host opens it. Try:\n"
            << "  hormodular drive --port " << emulated->ptyPath() << " --led\n"
            << "  hormodular drive robots/" << (args.boards == 2 ? "multidof-9-quad" : "multidof-7-tripod")
            << ".xml --port " << emulated->ptyPath() << " --time 10\n"
            << "Ctrl-C stops it.\n";
  const auto start = std::chrono::steady_clock::now();
  auto lastPrint = start;
  while (!stopRequested) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    printDiagnostics(emulated->takeNotes());
    const auto now = std::chrono::steady_clock::now();
    if (args.seconds > 0 && now - start > std::chrono::duration<double>(args.seconds)) break;
    if (args.pulses && now - lastPrint > std::chrono::seconds(1)) {
      printPulses(*emulated);
      lastPrint = now;
    }
  }
  printDiagnostics(emulated->takeNotes());
  std::cout << "servo pulse widths when stopped (" << std::fixed << std::setprecision(2) << emulated->simulatedSeconds()
            << " s of board time, " << emulated->bytesReceived() << " bytes received):\n";
  printPulses(*emulated);
#endif
}

}  // namespace

void registerBoardCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("board", "Run the real firmware on emulated boards (simavr) behind a pseudo-terminal");
  sub->footer("Prints the pty's path on stdout; `hormodular drive … --port PATH` drives it like a real board.");
  auto args = std::make_shared<BoardArgs>();
  addNumberOption(sub, "--boards", args->boards, NumberRule::wholeBetween(1, 2),
                  "1 (up to 8 servos) or 2 (master + second board on I2C, 16 servos)");
  sub->add_option("--firmware", args->firmware,
                  "Folder with hormodular-master.elf and hormodular-slave.elf (default: beside the binary)");
  sub->add_flag("--pulses", args->pulses, "Print the servo pulse widths measured on the pins every second");
  addNumberOption(sub, "--seconds", args->seconds, NumberRule::between(0, 1e7, " s"),
                  "Stop after this many wall-clock seconds (default 0: until Ctrl-C)");
  sub->callback([args] { board(*args); });
}

}  // namespace hormodular::cli
