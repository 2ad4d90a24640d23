// SPDX-License-Identifier: GPL-3.0-or-later
// A plugin defined only in the tests (docs/architecture.md "Registries"): one file, one
// HORMODULAR_PLUGIN() registering a gait model, a terrain kind and a fitness measure of its own.
// tests/plugin/plugin_test.cpp and tests/python/test_plugin.py load it into the CLI, evolve (with
// resume) and Python, which know nothing of them. HORMODULAR_TEST_CLASH=… makes it register
// something the registries refuse.
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/plugins.hpp"
#include "hormodular/robot/fitness.hpp"
#include "hormodular/sim/terrain.hpp"

namespace {

using namespace hormodular;

// φ(t) = O + A · tanh(S · sin(2πft + Φ)) / tanh(S): a sinusoid squared off by its sharpness S.
class SquareWave final : public Oscillator {
 public:
  SquareWave(const OscillatorParams& params, double frequencyHz, double sharpness)
      : params_(params), frequencyHz_(frequencyHz), sharpness_(sharpness) {}
  double advance(double t) override {
    const double wave = std::sin(2 * std::numbers::pi * frequencyHz_ * t + params_.phase * std::numbers::pi / 180);
    return clampJoint(params_.offset + params_.amplitude * std::tanh(sharpness_ * wave) / std::tanh(sharpness_));
  }
  std::unique_ptr<Oscillator> clone() const override { return std::make_unique<SquareWave>(*this); }

 private:
  OscillatorParams params_;
  double frequencyHz_, sharpness_;
};

class SquareWaveModel final : public GaitModel {
 public:
  std::string name() const override { return "square-wave"; }
  std::string help() const override { return "a sinusoid squared off by its sharpness S (a test plugin's)"; }
  std::vector<GaitColumn> extraColumns() const override {
    return {{"S", "sharpness", NumberRule::between(0.5, 10), 3.0}};
  }
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double>) const override {
    return std::make_unique<SquareWave>(params, frequencyHz, extraValue(*this, params, 0));
  }
};

// Ridges across x: a height field HEIGHT_M high, PERIOD_M from crest to crest.
class Ridges final : public TerrainKind {
 public:
  explicit Ridges(std::string example = "ridges:0.01:0.4") : example_(std::move(example)) {}
  std::string name() const override { return "ridges"; }
  std::string help() const override { return "ridges across x, HEIGHT_M high, PERIOD_M apart (a test plugin's)"; }
  std::string form() const override { return "ridges:HEIGHT_M[:PERIOD_M]"; }
  std::string example() const override { return example_; }
  std::vector<TerrainParameter> parameters() const override {
    return {{"ridge height", NumberRule::positive(0.2, " m"), std::nullopt},
            {"ridge period", {0.05, 5, false, false, " m"}, 0.5}};
  }
  std::optional<HeightField> heightField(const Terrain& t) const override {
    constexpr int samples = 201;
    constexpr double half = 2.0;
    std::vector<double> metres;
    for (int r = 0; r < samples; ++r)
      for (int c = 0; c < samples; ++c) {
        const double x = -half + 2 * half * c / (samples - 1);
        metres.push_back(t.number(0) * 0.5 * (1 - std::cos(2 * std::numbers::pi * x / t.number(1))));
      }
    return heightFieldFromMetres(std::move(metres), samples, samples, half, half);
  }

 private:
  std::string example_;
};

// Speed along a heading: how far the centre went along DEG (from +x towards +y) per second.
class Heading final : public FitnessMeasure {
 public:
  explicit Heading(std::string name = "heading") : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  std::string help() const override { return "speed along the heading DEG (a test plugin's)"; }
  std::string form() const override { return name_ + ":DEG"; }
  std::string example() const override { return name_ + ":90"; }
  std::vector<SpecParameter> parameters() const override {
    return {{"heading", NumberRule::between(-360, 360, "°"), 0.0}};
  }
  std::string unit() const override { return "cm/s"; }
  double displayScale() const override { return 100; }
  double score(const RunMeasures& run, const std::vector<double>& numbers) const override {
    const double a = numbers.at(0) * std::numbers::pi / 180;
    return ((run.end[0] - run.start[0]) * std::cos(a) + (run.end[1] - run.start[1]) * std::sin(a)) / run.seconds;
  }

 private:
  std::string name_;
};

}  // namespace

HORMODULAR_PLUGIN() {
  const char* clash = std::getenv("HORMODULAR_TEST_CLASH");
  const std::string what = clash ? clash : "";
  if (what == "terrain-example") return registerTerrainKind(std::make_shared<Ridges>("ridges:tall"));
  if (what == "fitness-name") return registerFitness(std::make_shared<Heading>("speed"));
  if (what == "empty-name") return registerFitness(std::make_shared<Heading>(""));
  registerGaitModel(std::make_shared<SquareWaveModel>());
  registerTerrainKind(std::make_shared<Ridges>());
  registerFitness(std::make_shared<Heading>());
}
