// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/fitness.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/error.hpp"
#include "hormodular/robot/runner.hpp"

namespace hormodular {

namespace {

// The thesis' fitness: the straight-line distance of the centre over the run's time (m/s).
class Speed final : public FitnessMeasure {
 public:
  std::string name() const override { return "speed"; }
  std::string help() const override {
    return "the straight-line distance of the centre of mass over the run's time (the thesis'; the default)";
  }
  std::string unit() const override { return "cm/s"; }
  double displayScale() const override { return 100; }
  double score(const RunMeasures& run, const std::vector<double>&) const override {
    return std::hypot(run.end[0] - run.start[0], run.end[1] - run.start[1]) / run.seconds;
  }
};

// Speed along a heading: the centre's displacement projected on DEG, over the run's time (m/s).
class Direction final : public FitnessMeasure {
 public:
  std::string name() const override { return "direction"; }
  std::string help() const override {
    return "the distance the centre of mass went along the heading DEG (from +x towards +y) over the run's time";
  }
  std::string form() const override { return "direction:DEG"; }
  std::string example() const override { return "direction:90"; }
  std::vector<SpecParameter> parameters() const override {
    return {{"heading", NumberRule::between(-360, 360, "°"), std::nullopt}};
  }
  std::string unit() const override { return "cm/s"; }
  double displayScale() const override { return 100; }
  double score(const RunMeasures& run, const std::vector<double>& numbers) const override {
    const double a = numbers.at(0) * std::numbers::pi / 180;
    return ((run.end[0] - run.start[0]) * std::cos(a) + (run.end[1] - run.start[1]) * std::sin(a)) / run.seconds;
  }
};

// How much closer the centre came to the point (X, Y) over the run, per second (m/s).
class Target final : public FitnessMeasure {
 public:
  std::string name() const override { return "target"; }
  std::string help() const override {
    return "how much closer the centre of mass came to the point (X, Y) in metres, over the run's time";
  }
  std::string form() const override { return "target:X:Y"; }
  std::string example() const override { return "target:1:0"; }
  std::vector<SpecParameter> parameters() const override {
    return {{"x", NumberRule::between(-1e4, 1e4, " m"), std::nullopt},
            {"y", NumberRule::between(-1e4, 1e4, " m"), std::nullopt}};
  }
  std::string unit() const override { return "cm/s"; }
  double displayScale() const override { return 100; }
  double score(const RunMeasures& run, const std::vector<double>& numbers) const override {
    const double x = numbers.at(0), y = numbers.at(1);
    const double before = std::hypot(run.start[0] - x, run.start[1] - y);
    const double after = std::hypot(run.end[0] - x, run.end[1] - y);
    return (before - after) / run.seconds;
  }
};

// The root module's net turn over the run's time (rad/s): counterclockwise seen from above with
// DIRECTION 1 (the default), clockwise with -1, either way with 0.
class Turn final : public FitnessMeasure {
 public:
  std::string name() const override { return "turn"; }
  std::string help() const override {
    return "the robot's net turn about the vertical over the run's time: DIRECTION 1 counterclockwise (the "
           "default), -1 clockwise, 0 either way";
  }
  std::string form() const override { return "turn[:DIRECTION]"; }
  std::string example() const override { return "turn:-1"; }
  std::vector<SpecParameter> parameters() const override {
    return {{"direction", NumberRule::wholeBetween(-1, 1), 1.0}};
  }
  std::string unit() const override { return "°/s"; }
  double displayScale() const override { return 180 / std::numbers::pi; }
  double score(const RunMeasures& run, const std::vector<double>& numbers) const override {
    if (!run.work) return std::nan("");
    const double rate = run.work->yaw / run.seconds;
    return numbers.at(0) == 0 ? std::abs(rate) : numbers.at(0) * rate;
  }
};

// The servos' work over the robot's weight times the distance its centre went (dimensionless).
class CostOfTransport final : public FitnessMeasure {
 public:
  std::string name() const override { return "cost-of-transport"; }
  std::string help() const override {
    return "the servos' mechanical work (the sum of |torque x joint speed| dt) over mass x g x the straight-line "
           "distance of the centre of mass";
  }
  std::string unit() const override { return ""; }
  bool lowerIsBetter() const override { return true; }
  // Walking robots and animals spend 0.1 to 10; a gait that needs 50 counts nothing in a front.
  double frontReference() const override { return 50; }
  double score(const RunMeasures& run, const std::vector<double>&) const override { return costOfTransport(run); }
};

FitnessRegistry& registry() {
  static FitnessRegistry measures(
      "fitness measure",
      {std::make_shared<Speed>(), std::make_shared<Direction>(), std::make_shared<Target>(), std::make_shared<Turn>(),
       std::make_shared<CostOfTransport>()},
      [](const FitnessMeasure& measure) {
        try {
          auto fields = splitSpec(measure.example());
          if (!fields.empty()) fields.erase(fields.begin());
          parseSpecNumbers(fields, measure.parameters(), measure.example(), measure.form(), "its example");
        } catch (const Error& e) {
          throw Error("registering the fitness measure \"" + measure.name() + "\": its example \"" + measure.example() +
                      "\" does not parse: " + e.what());
        }
      });
  return measures;
}

}  // namespace

double costOfTransport(const RunMeasures& run) {
  if (!run.work || !(run.work->mass > 0)) return std::nan("");
  const double distance = std::hypot(run.end[0] - run.start[0], run.end[1] - run.start[1]);
  return run.work->energy / (run.work->mass * kStandardGravity * std::max(distance, kLeastTransportDistance));
}

RunTaskMeasures taskMeasures(const RunMeasures& run) {
  RunTaskMeasures m;
  m.displacement[0] = run.end[0] - run.start[0];
  m.displacement[1] = run.end[1] - run.start[1];
  m.headingDeg = std::atan2(m.displacement[1], m.displacement[0]) * 180 / std::numbers::pi;
  if (run.work) {
    m.energy = run.work->energy;
    m.costOfTransport = costOfTransport(run);
    m.yawRateDegS = run.work->yaw / run.seconds * 180 / std::numbers::pi;
  }
  return m;
}

const FitnessRegistry& fitnessMeasures() {
  return registry();
}

void registerFitness(std::shared_ptr<const FitnessMeasure> measure) {
  registry().add(std::move(measure));
}

const FitnessMeasure& Fitness::definition() const {
  return *fitnessMeasures().get(kind, "the fitness");
}

std::optional<double> Fitness::score(const RunResult& run) const {
  if (isDefault()) return run.speed;
  if (!run.measures) return std::nullopt;
  const double score = definition().score(*run.measures, numbers);
  if (std::isnan(score)) return std::nullopt;
  return score;
}

Fitness parseFitness(const std::string& spec, const std::string& what) {
  auto fields = splitSpec(spec);
  if (fields.empty() || fields[0].empty())
    throw Error(what + ": an empty fitness (known: " + fitnessMeasures().namesText() + ")");
  const auto measure = fitnessMeasures().get(fields[0], what);
  fields.erase(fields.begin());
  Fitness f;
  f.kind = measure->name();
  f.numbers = parseSpecNumbers(fields, measure->parameters(), spec, measure->form(), what);
  return f;
}

std::string fitnessSpec(const Fitness& fitness) {
  const std::string numbers = specNumbersText(fitness.numbers, fitness.definition().parameters());
  return fitness.kind + (numbers.empty() ? "" : ":" + numbers);
}

std::string fitnessFormsText() {
  std::vector<std::string> forms;
  for (const auto& measure : fitnessMeasures().entries()) forms.push_back(measure->form());
  return namesInWords(forms);
}

}  // namespace hormodular
