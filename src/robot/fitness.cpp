// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/fitness.hpp"

#include <cmath>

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

FitnessRegistry& registry() {
  static FitnessRegistry measures("fitness measure", {std::make_shared<Speed>()}, [](const FitnessMeasure& measure) {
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
  return definition().score(*run.measures, numbers);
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
