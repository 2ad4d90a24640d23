// SPDX-License-Identifier: GPL-3.0-or-later
// What runs inside one module (docs/spec.md §5, docs/architecture.md): identical in every module, it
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
#include "hormodular/gait/module_rule.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone.hpp"
#include "hormodular/topology/local_id.hpp"

namespace hormodular {

enum class ModuleRole { Unknown, Head, Shoulder, Limb, Leg };
std::string roleName(ModuleRole role);

// The module's own sensors, read at every communication and every control step.
struct ModuleSensors {
  double jointAngleDeg = 0;
  double jointVelocityDegS = 0;
  Orientation orientation;         // from the IMU at the start, rounded to quarter turns (discovery)
  bool orientationTrusted = true;  // false: the IMU reading was too far from any quarter turn
  // The IMU now (simulation; with --imu-noise): gravity's direction in the module's frame (a unit
  // vector; (0, 0, -1) when the module lies as its frame) and the angular rate about its axes.
  // imuLive is false where the backend has no IMU (the real robot's boards): both hold still.
  bool imuLive = false;
  std::array<double, 3> gravity{0, 0, -1};
  std::array<double, 3> angularRateDegS{0, 0, 0};
};

// The module's clock: the communication step it is in, the time, and its control period.
struct ModuleClock {
  long step = 0;    // communication step
  double time = 0;  // s
  double dt = 0;    // s, control period
  // Where a free-running oscillator of this module starts (radians): its power-on state, drawn
  // for every module under --random-phase; nullopt: it follows the clock.
  std::optional<double> startPhase;
};

// Where a module's gait parameters came from.
// Default: the default gait's rule (no table matched); Rule: `--gait-model rule:FILE`.
enum class GaitOrigin { None, Table, Default, Rule };
std::string gaitOriginName(GaitOrigin origin);  // "none", "table", "default", "rule"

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
  GaitOrigin gait = GaitOrigin::None;       // what it runs
  std::optional<RulePlace> rulePlace;       // tree protocol: its place, the rule's inputs

  bool operator==(const ModuleStatus&) const = default;
};

class ModuleProgram {
 public:
  virtual ~ModuleProgram() = default;
  // Once per communication step: read and clear the input buffers, work out what the module is,
  // put the hormones to send in the output buffers, and set the gait parameters.
  virtual void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) = 0;
  // Every control step: the joint target in degrees (0, holding still, until parameters are known).
  // A program may keep state here (an oscillator it integrates, a filter of its sensors).
  virtual double control(const ModuleClock& clock, const ModuleSensors& sensors) = 0;
  virtual ModuleStatus status() const = 0;
  // For reports only (phase locking): the phase its oscillator shares with the neighbours.
  virtual std::optional<double> sharedPhase(double time) const {
    (void)time;
    return std::nullopt;
  }
};

struct ModuleProgramSetup;
using ModuleProgramFactory = std::function<std::unique_ptr<ModuleProgram>(const ModuleProgramSetup&)>;

// What every module of a robot carries: the same program, gait tables and gait model.
struct ModuleProgramSetup {
  Protocol protocol = Protocol::tree();
  std::shared_ptr<const GaitLibrary> gaits;  // may be null: discovery only
  GaitModelPtr gaitModel = defaultGaitModel();
  ModuleProgramFactory program = nullptr;  // a program of your own (closed-loop, …); empty: the protocol's
  // Tree protocol: a configuration with no table runs the default gait the modules derive
  // themselves (tree_program.hpp); false: it holds still.
  bool defaultGait = true;
  ModuleRulePtr defaultRule = shippedRule();  // what the default gait runs
  // s: the links' nominal delay, a property of the bus the firmware is built for (the hormone
  // controller sets it from its transport); coupled oscillators allow for it.
  double linkLatency = 0;
};
std::unique_ptr<ModuleProgram> makeModuleProgram(const ModuleProgramSetup& setup);

// What a module's pings tell it about one connector: the connector it is bolted to, the mating
// rotation seen from here, and the neighbour's orientation (docs/spec.md §3.3).
struct PingLink {
  Connector remote = Connector::Front;
  int rotation = 0;
  Orientation remoteOrientation;
};
// Per connector, from the pings received: a ping no bolted module could send is not trusted.
std::array<std::optional<PingLink>, kConnectorCount> readPingLinks(const ModulePorts& ports, const Orientation& own);
LocalId localIdOf(const std::array<std::optional<PingLink>, kConnectorCount>& links);

// Steps without a hormone on a connector after which its neighbour counts as gone: a module
// notices a lost neighbour within this many of its communication steps (0.8 s at t_comm = 100 ms).
// Eight lost pings in a row happen once in 10^8 steps at 10 % loss, once in 15 000 at 30 % (then
// the neighbour drops out for a moment and the protocol settles again).
inline constexpr long kLinkTimeoutSteps = 8;

// The oscillator a module runs, rebuilt only when its parameters change (a stateful one goes on
// from the phase the old one had). For coupled models it also carries the phase hormones.
class ModuleGait {
 public:
  // Sets the parameters; returns true when they changed.
  bool set(const GaitModel& model, const OscillatorParams& params, double frequencyHz, GaitOrigin origin,
           const ModuleClock& clock);
  void clear() {
    oscillator_.reset();
    params_.reset();
    origin_ = GaitOrigin::None;
  }
  // At every communication, before the program clears its input buffers: hands the neighbours'
  // phases to the oscillator and sends its own out of every connector (coupled models only).
  void communicate(ModulePorts& ports, const ModuleClock& clock, double linkLatency);
  // Hands the module's sensors to the oscillator (feedback models), then advances it.
  double control(const ModuleClock& clock, const ModuleSensors& sensors);
  std::optional<OscillatorParams> parameters() const { return params_; }
  GaitOrigin origin() const { return origin_; }
  std::optional<double> sharedPhase(double time) const {
    return oscillator_ ? oscillator_->sharedPhase(time) : std::nullopt;
  }

 private:
  std::unique_ptr<Oscillator> oscillator_;
  std::optional<OscillatorParams> params_;
  double frequency_ = 0;
  GaitOrigin origin_ = GaitOrigin::None;
  std::array<std::optional<long>, kConnectorCount> lastHeard_;  // the step a phase last came in
};

}  // namespace hormodular
