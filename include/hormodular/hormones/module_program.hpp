// SPDX-License-Identifier: GPL-3.0-or-later
// What runs inside one module (SPEC §5, ARCHITECTURE "Round 2"): identical in every module, it
// sees its four ports, its own sensors (joint angle, IMU orientation) and its clock, and makes
// hormones on its ports and one joint target. It cannot see the robot description or any other
// module: this header does not even declare them (tests/hormones/isolation_test.cpp fails to
// compile if that changes). Protocols (thesis, tree, …) are implementations of ModuleProgram.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone.hpp"
#include "hormodular/topology/local_id.hpp"

namespace hormodular {

enum class ModuleRole { Unknown, Head, Shoulder, Limb, Leg };
std::string roleName(ModuleRole role);

// The module's own sensors.
struct ModuleSensors {
  double jointAngleDeg = 0;
  Orientation orientation;         // from the IMU, rounded to quarter turns
  bool orientationTrusted = true;  // false: the IMU reading was too far from any quarter turn
};

// The module's clock: the communication step it is in, the time, and its control period.
struct ModuleClock {
  long step = 0;    // communication step
  double time = 0;  // s
  double dt = 0;    // s, control period
};

// What a module knows, for reports (discover, simulate --json).
struct ModuleStatus {
  std::optional<LocalId> localId;
  ModuleRole role = ModuleRole::Unknown;
  std::optional<std::uint64_t> configuration;  // thesis: configuration ID; tree: signature
  std::optional<GaitTable::Key> key;           // its gait-table key
  std::optional<long> discoveredStep;          // the communication step it got its parameters
  std::optional<OscillatorParams> parameters;  // what it runs
  bool isHead = false;                         // thesis: the head; tree: the root of the tree
  bool orientationTrusted = true;
  std::optional<int> unrecognisedLegCount;  // thesis: a head that could not name the configuration

  bool operator==(const ModuleStatus&) const = default;
};

class ModuleProgram {
 public:
  virtual ~ModuleProgram() = default;
  // Once per communication step: read and clear the input buffers, work out what the module is,
  // put the hormones to send in the output buffers, and set the gait parameters.
  virtual void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) = 0;
  // Every control step: the joint target in degrees (0, holding still, until parameters are known).
  virtual double jointTarget(const ModuleClock& clock, const ModuleSensors& sensors) const = 0;
  virtual ModuleStatus status() const = 0;
};

struct ModuleProgramSetup;
using ModuleProgramFactory = std::function<std::unique_ptr<ModuleProgram>(const ModuleProgramSetup&)>;

// What every module of a robot carries: the same program, gait tables and gait model.
struct ModuleProgramSetup {
  Protocol protocol = Protocol::Tree;
  std::shared_ptr<const GaitLibrary> gaits;  // may be null: discovery only
  GaitModelPtr gaitModel = defaultGaitModel();
  ModuleProgramFactory program = nullptr;  // a program of your own (closed-loop, …); empty: the protocol's
};
std::unique_ptr<ModuleProgram> makeModuleProgram(const ModuleProgramSetup& setup);

// What a module's pings tell it about one connector: the connector it is bolted to, the mating
// rotation seen from here, and the neighbour's orientation (SPEC §3.3).
struct PingLink {
  Connector remote = Connector::Front;
  int rotation = 0;
  Orientation remoteOrientation;
};
// Per connector, from the pings received: a ping no bolted module could send is not trusted.
std::array<std::optional<PingLink>, kConnectorCount> readPingLinks(const ModulePorts& ports, const Orientation& own);
LocalId localIdOf(const std::array<std::optional<PingLink>, kConnectorCount>& links);

// The oscillator a module runs, rebuilt only when its parameters change.
class ModuleGait {
 public:
  // Sets the parameters; returns true when they changed.
  bool set(const GaitModel& model, const OscillatorParams& params, double frequencyHz);
  void clear() {
    oscillator_.reset();
    params_.reset();
  }
  double angleAt(double timeSeconds) const { return oscillator_ ? oscillator_->angleAt(timeSeconds) : 0.0; }
  std::optional<OscillatorParams> parameters() const { return params_; }

 private:
  std::unique_ptr<Oscillator> oscillator_;
  std::optional<OscillatorParams> params_;
  double frequency_ = 0;
};

}  // namespace hormodular
