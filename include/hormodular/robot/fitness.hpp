// SPDX-License-Identifier: GPL-3.0-or-later
// Fitness by name (--fitness, docs/spec.md §6): what one run of a gait is worth. A measure reads
// what the run measured (its simulated time and where the centre of mass started and ended) and
// its own numbers ("direction:DEG" → DEG). `speed` — the straight-line distance of the centre over
// the run's time, the thesis' fitness — is the default and is computed exactly as it always was.
// A new measure is one class and one registerFitness() (docs/architecture.md "Registries").
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/registry.hpp"
#include "hormodular/robot/backend.hpp"

namespace hormodular {

struct RunResult;

// What a run measured, for a fitness.
struct RunMeasures {
  double seconds = 0;                    // simulated
  std::array<double, 3> start{}, end{};  // the centre of mass at the start and the end, m (world)
  std::optional<RobotWork> work;         // energy, mass, turn; nullopt where the backend cannot measure them
};

inline constexpr double kStandardGravity = 9.81;  // m/s², MuJoCo's default and the model's
// Below this the cost of transport takes this distance: a robot that went nowhere has a large,
// finite cost, so that optimisers can rank it.
inline constexpr double kLeastTransportDistance = 0.001;  // m

// Every measure of a run, whatever the fitness (simulate's report and --json, Python's results).
struct RunTaskMeasures {
  double headingDeg = 0;                  // the direction the centre went, from +x towards +y, (−180, 180]
  std::array<double, 2> displacement{};   // m, the centre's end minus its start
  std::optional<double> energy;           // J
  std::optional<double> costOfTransport;  // energy / (m·g·distance)
  std::optional<double> yawRateDegS;      // the root's net turn over the run, counterclockwise
};
RunTaskMeasures taskMeasures(const RunMeasures& run);
double costOfTransport(const RunMeasures& run);  // NaN without the work

class FitnessMeasure {
 public:
  virtual ~FitnessMeasure() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;
  virtual std::string form() const { return name(); }     // "direction:DEG"
  virtual std::string example() const { return name(); }  // parsed when it is registered
  virtual std::vector<SpecParameter> parameters() const { return {}; }
  // How reports show a score: score × displayScale() in unit() ("cm/s" for a speed in m/s).
  virtual std::string unit() const = 0;
  virtual double displayScale() const { return 1; }
  virtual bool lowerIsBetter() const { return false; }
  // The worst score, as shown, that still counts in a front's hypervolume (evolve --objectives).
  virtual double frontReference() const { return 0; }
  // The run's score (SI units) with the spec's numbers; NaN when the run lacks what it needs (a
  // cost of transport without the energy), which Fitness::score reports as not measured.
  virtual double score(const RunMeasures& run, const std::vector<double>& numbers) const = 0;
};

using FitnessRegistry = Registry<FitnessMeasure>;
const FitnessRegistry& fitnessMeasures();
// Refuses a name given twice and a measure whose example() does not parse.
void registerFitness(std::shared_ptr<const FitnessMeasure> measure);

inline constexpr const char* kDefaultFitnessName = "speed";

// A fitness: its measure's name and its numbers. A value (checkpointed, compared).
struct Fitness {
  std::string kind = kDefaultFitnessName;
  std::vector<double> numbers;

  bool isDefault() const { return kind == kDefaultFitnessName; }
  const FitnessMeasure& definition() const;  // throws Error for a measure this program lacks
  // The run's score; nullopt when the run measured no centre (a real robot) — for `speed` the
  // run's speed exactly.
  std::optional<double> score(const RunResult& run) const;
  bool operator==(const Fitness&) const = default;
};

// "speed", "direction:90" (docs/spec.md §6); throws Error naming `what`.
Fitness parseFitness(const std::string& spec, const std::string& what = "--fitness");
std::string fitnessSpec(const Fitness& fitness);
// "speed, direction:DEG or …": every measure's form, for --help.
std::string fitnessFormsText();

}  // namespace hormodular
