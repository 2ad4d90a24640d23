// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/robot/timing.hpp"
#include "hormodular/sim/terrain.hpp"
#include "hormodular/topology/module_geometry.hpp"

namespace hormodular {

// How MuJoCo finds the pairs of boxes that may touch.
enum class ContactPairs {
  Broadphase,  // MuJoCo's sweep over every geom each step (round 1)
  Auto,        // every pair that may touch listed in the model for small robots (no sweep), the sweep for large ones
};

// How the servo's speed loop (torque = velocity gain × speed error) enters MuJoCo's integrator.
enum class ServoLoop {
  Explicit,  // the torque from the state at the start of the step (round 1)
  Implicit,  // the velocity gain as joint damping, which MuJoCo's Euler integrator takes implicitly:
             // the same servo, stable and accurate at larger steps
};

// Physics and servo settings with documented defaults (docs/simulation.md). The defaults
// are the preset "default"; physicsPreset() gives the others.
struct SimulationSettings {
  ModuleShape module = cad::defaultModule();  // what the robot is built of (--module); withModule()
  double timestep = kDefaultStepPeriod;       // s, MuJoCo timestep (chosen from measurements, docs/simulation.md)
  double friction = 1.0;                      // sliding friction coefficient of every contact
  double torqueLimit = module.servoTorque;    // N·m, servo stall torque (the module's servo)
  double speedLimit = module.servoSpeed;      // rad/s, servo top speed
  double positionGain = 20.0;                 // 1/s: commanded speed = gain × angle error, clamped to the top speed
  double velocityGain = 0.2;                  // N·m·s/rad: torque = gain × speed error, clamped to the torque limit
  double armature = 0.002;                    // kg·m², reflected rotor inertia of the servo gearbox
  double contactTimeConstant = 0.02;          // s, MuJoCo solref[0]: contact softness
  double contactDampingRatio = 1.0;           // MuJoCo solref[1]
  int solverIterations = 50;                  // MuJoCo solver iterations per step
  ContactPairs contactPairs = ContactPairs::Auto;
  ServoLoop servoLoop = ServoLoop::Implicit;
  // The ground (--terrain, terrain.hpp): not a settings-file key, since a run may walk on several.
  Terrain terrain;

  // Throws Error naming the setting when a value is out of range.
  void validate() const;
  bool operator==(const SimulationSettings&) const = default;
};

// Named starting points for the settings: "default" (SimulationSettings{}) and "round1" (the
// settings of round 1: 2 ms steps, MuJoCo's broad phase, explicit servo loop), kept so that old results can be rerun.
// nullopt for an unknown name.
std::optional<SimulationSettings> physicsPreset(const std::string& name);
std::vector<std::string> physicsPresetNames();

// `settings` built of the module named `module` (cad::simulatedModuleNames()): its shape, and its
// servo's torque and speed as the limits. Throws Error listing the names for an unknown one.
SimulationSettings withModule(SimulationSettings settings, const std::string& module);

const char* contactPairsName(ContactPairs pairs);  // "broadphase", "auto"
const char* servoLoopName(ServoLoop loop);         // "explicit", "implicit"

// JSON object with any of the keys: module (a name, applied first: its shape, servo torque and
// speed), timestep_s, friction, torque_limit_nm, speed_limit_rad_s, position_gain, velocity_gain, armature_kg_m2,
// contact_time_constant_s, contact_damping_ratio, solver_iterations, contact_pairs ("broadphase" or "auto"), servo_loop
// ("explicit" or "implicit"). Missing keys keep the values of `base`; unknown keys are an error.
SimulationSettings readSettingsFile(const std::filesystem::path& file, SimulationSettings base = {});
// The same keys from a JSON object already read (Python's Settings); errors name `where`.
SimulationSettings settingsFromJson(const nlohmann::json& object, SimulationSettings base, const std::string& where);
std::string settingsToJson(const SimulationSettings& settings);
nlohmann::ordered_json settingsObject(const SimulationSettings& settings);  // what settingsToJson writes

}  // namespace hormodular
