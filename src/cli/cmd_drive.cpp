// SPDX-License-Identifier: GPL-3.0-or-later
// The thesis' evaluate-gaits-serial: the controllers run on the PC, the joint angles stream to the board.
#include <iomanip>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/serial/serial_backend.hpp"
#include "hormodular/serial/wire.hpp"

namespace hormodular::cli {

namespace {

struct DriveArgs {
  RunCli run;
  std::string port;
  double stepMs = 2.0;
  bool led = false;
  int bootTimeoutMs = 3000;
};

void drive(DriveArgs& args) {
  if (args.led) {
    SerialBackend board(args.port, 1, SerialOptions{0.002, std::chrono::milliseconds(args.bootTimeoutMs)});
    board.toggleLed();
    const auto status = board.status();
    std::cout << "LED toggled on " << args.port << ": now " << (status.led ? "on" : "off") << "\n";
    return;
  }
  if (args.run.robot.empty()) throw Error("give ROBOT.xml (or --led to test the connection)");
  if (args.run.imuNoise != 0)
    throw Error("--imu-noise: the real robot's modules have no IMU (their orientations come from the robot file)");
  if (!args.run.sim.terrains.empty())
    throw Error("--terrain: the real robot walks on the real floor (terrains are for simulations)");
  if (!(args.stepMs > 0)) throw Error("--step-ms must be positive");
  PreparedRun prepared = prepareRun(args.run);
  const int joints = prepared.loaded.robot->moduleCount();
  if (joints > wire::kMaxJoints)
    throw Error("the robot has " + std::to_string(joints) + " joints; two boards drive at most 16");
  bool increased = false;
  const double period =
      chooseUpdatePeriod(args.stepMs / 1000, joints, prepared.options.communicationPeriod, &increased);
  if (increased)
    std::cerr << "warning: a frame for " << joints << " joints is " << wire::frameBytes(joints)
              << " bytes = " << std::fixed << std::setprecision(2) << wire::frameSeconds(joints) * 1000
              << " ms at 57600 baud; sending one every " << period * 1000 << " ms instead of " << args.stepMs
              << " ms\n";
  prepared.options.controlPeriod = period;
  if (!prepared.unrecognisedMessage().empty()) std::cerr << "note: " << prepared.unrecognisedMessage() << "\n";

  SerialBackend board(args.port, joints, SerialOptions{period, std::chrono::milliseconds(args.bootTimeoutMs)});
  std::cerr << "driving " << prepared.loaded.robot->name() << " on " << args.port << " (" << (joints > 8 ? 2 : 1)
            << " board" << (joints > 8 ? "s" : "") << ") for " << prepared.options.duration << " s, "
            << prepared.description << "\n";
  const RunResult result = runController(board, *prepared.controller, prepared.options);
  std::cout << prepared.loaded.robot->name() << " on " << args.port << ", " << prepared.description << "\n\n";
  if (prepared.hormones) {
    printModuleTable(*prepared.hormones);
    if (const auto steps = prepared.hormones->discoverySteps())
      std::cout << "\n  discovery    " << *steps << " communication steps\n";
  }
  std::cout << std::fixed << "  sent         " << board.framesSent() << " frames, " << board.bytesSent()
            << " bytes, one every " << std::setprecision(2) << period * 1000 << " ms, for " << std::setprecision(2)
            << result.simulatedTime << " s\n"
            << "  distance     not measured: " << board.distanceUnavailableReason() << "\n";
  if (board.unexpectedBytes() > 0)
    std::cout << "  warning      the board sent " << board.unexpectedBytes() << " unexpected bytes (ignored)\n";
}

}  // namespace

void registerDriveCommand(CLI::App& app) {
  auto* sub =
      app.add_subcommand("drive", "Drive the real robot: the controllers run here, joint angles stream to the board");
  sub->footer(
      "  hormodular drive robots/multidof-7-tripod.xml --port /dev/ttyUSB0 --time 30\n"
      "  hormodular drive --port /dev/ttyUSB0 --led        toggles the board's LED (connection test)\n"
      "Try it without hardware: hormodular board   (prints the port of an emulated board)");
  auto args = std::make_shared<DriveArgs>();
  args->run.addTo(sub, 30.0, false);
  sub->add_option("--port", args->port, "Serial port of the board (e.g. /dev/ttyUSB0)")->required();
  addNumberOption(sub, "--step-ms", args->stepMs, NumberRule::positive(1000, " ms"),
                  "Time between frames, ms (default 2; never shorter than the bytes take)");
  addNumberOption(sub, "--boot-timeout-ms", args->bootTimeoutMs, NumberRule::wholeBetween(1, 600000, " ms"),
                  "How long to wait for the board's \"Ok!\" (default 3000)");
  sub->add_flag("--led", args->led, "Only toggle the LED and report its state");
  sub->callback([args] { drive(*args); });
}

}  // namespace hormodular::cli
