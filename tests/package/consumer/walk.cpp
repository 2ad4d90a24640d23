// SPDX-License-Identifier: GPL-3.0-or-later
// Load a robot, build its simulation, run the hormone controller: the library's main path.
#include <hormodular/hormodular.hpp>
#include <iostream>

int main() {
  using namespace hormodular;
  const std::filesystem::path data = HORMODULAR_DATA_DIR;
  try {
    const LoadedRobot loaded = loadRobotFile(data / "robots/multidof-7-tripod.xml");
    Diagnostics notes;
    auto gaits = std::make_shared<GaitLibrary>(
        readGaitLibrary(data / "gaits/thesis", {frequencyTablePath(data / "gaits/thesis")}, &notes));
    HormoneController controller(loaded.robot, ModuleProgramSetup{Protocol::thesis(), gaits});
    const SimulationSettings settings;
    MujocoSimulation simulation(MujocoModel::build(loaded.robot, settings));
    RunOptions options;
    options.duration = 3;
    const RunResult result = runController(simulation, controller, options);
    std::cout << loaded.robot->name() << " walked " << result.distance.value_or(0) << " m in " << result.simulatedTime
              << " s; discovery " << controller.discoverySteps().value_or(-1) << " steps\n";
  } catch (const Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
