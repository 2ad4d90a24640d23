// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_gait.hpp"

#include <chrono>
#include <cmath>
#include <pagmo/algorithm.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/gait/gait_model.hpp"

namespace hormodular::bodies {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The parent's parameters for every key the child shares, the drawn ones elsewhere; the
// parent's frequency. Genes outside the child's bounds are clipped into them.
pagmo::vector_double inheritedVector(const GaitProblem& problem, const nlohmann::json& parent,
                                     pagmo::vector_double drawn) {
  const auto [low, high] = problem.get_bounds();
  const size_t width = (drawn.size() - 1) / std::max<size_t>(problem.keys().size(), 1);
  for (size_t set = 0; set < problem.keys().size(); ++set)
    for (const auto& row : parent.at("sets")) {
      if (row.at("key").get<GaitTable::Key>() != problem.keys()[set]) continue;
      const auto& params = row.at("params");
      for (size_t k = 0; k < width && k < params.size(); ++k) drawn[set * width + k] = params[k].get<double>();
    }
  drawn.back() = parent.at("frequency").get<double>();
  for (size_t i = 0; i < drawn.size(); ++i) drawn[i] = std::clamp(drawn[i], low[i], high[i]);
  return drawn;
}

}  // namespace

nlohmann::json gaitJson(const KeyedGait& gait) {
  nlohmann::json sets = nlohmann::json::array();
  for (const auto& [key, p] : gait.table.rows()) {
    std::vector<double> params{p.amplitude, p.offset, p.phase};
    params.insert(params.end(), p.extra.begin(), p.extra.end());
    sets.push_back({{"key", key}, {"params", params}});
  }
  return {{"frequency", gait.frequency}, {"configuration", gait.configuration}, {"sets", sets}};
}

KeyedGait keyedGaitOf(const nlohmann::json& gait, const std::string& gaitModel, const std::string& robotName) {
  KeyedGait keyed;
  keyed.protocol = Protocol::tree();
  keyed.configuration = gait.at("configuration").get<std::uint64_t>();
  keyed.robotName = robotName;
  keyed.frequency = gait.at("frequency").get<double>();
  keyed.model = gaitModels().get(gaitModel);
  for (const auto& row : gait.at("sets")) {
    const auto params = row.at("params").get<std::vector<double>>();
    keyed.table.set(row.at("key").get<GaitTable::Key>(),
                    OscillatorParams(params.at(0), params.at(1), params.at(2), {params.begin() + 3, params.end()}));
  }
  return keyed;
}

nlohmann::json bodyTask(const BodyEvolutionConfig& config, const std::string& robotXml, const std::string& name,
                        std::uint64_t seed, const nlohmann::json* inherited) {
  return {{"config", config.toJson()},
          {"robot_xml", robotXml},
          {"name", name},
          {"seed", seed},
          {"inherited", inherited ? *inherited : nlohmann::json(nullptr)}};
}

nlohmann::json evaluateBodyTask(const nlohmann::json& task) {
  const BodyEvolutionConfig config = BodyEvolutionConfig::fromJson(task.at("config"), "a body's task");
  const nlohmann::json& inherited = task.at("inherited");
  const LearnedGait learned =
      learnGait(task.at("robot_xml").get<std::string>(), task.at("name").get<std::string>(), config,
                task.at("seed").get<std::uint64_t>(), inherited.is_null() ? nullptr : &inherited);
  return {{"ok", learned.ok},
          {"failure", learned.failure},
          {"score", learned.ok ? nlohmann::json(learned.score) : nlohmann::json(nullptr)},
          {"evaluations", learned.evaluations},
          {"seconds", learned.seconds},
          {"build_seconds", learned.buildSeconds},
          {"gait", learned.ok ? gaitJson(learned.gait) : nlohmann::json::object()}};
}

LearnedGait learnGait(const std::string& robotXml, const std::string& name, const BodyEvolutionConfig& config,
                      std::uint64_t seed, const nlohmann::json* inherited) {
  LearnedGait learned;
  const auto start = std::chrono::steady_clock::now();
  try {
    EvaluationSetup evaluation;
    evaluation.gaitModel = config.gaitModel;
    evaluation.fitness = config.fitness;
    // Built once: every inner evaluation of this body shares its model (the problem's pools).
    pagmo::problem problem{GaitProblem(robotXml, name, config.settings, config.bounds, config.evaluationTime,
                                       Protocol::tree(), evaluation)};
    learned.buildSeconds = secondsSince(start);
    const GaitProblem& gaits = *problem.extract<GaitProblem>();
    const pagmo::bfe evaluator{ThreadEvaluator(1)};
    const auto algorithm = evolutionAlgorithms().get(config.innerAlgorithm, "--inner-algorithm");
    pagmo::population population(problem, 0u, static_cast<unsigned>(seed & 0xffffffffu));
    for (unsigned i = 0; i < config.innerPopulation; ++i) {
      pagmo::vector_double x = population.random_decision_vector();
      if (i == 0 && inherited) x = inheritedVector(gaits, *inherited, std::move(x));
      population.push_back(x);
    }
    pagmo::algorithm search =
        algorithm->make(static_cast<unsigned>((seed >> 32) ^ (seed & 0xffffffffu)) + 1, evaluator);
    for (unsigned g = 0; g < config.innerGenerations(); ++g) population = search.evolve(population);
    learned.gait = gaits.keyedGait(population.champion_x());
    learned.score = displayedScore(evaluation.fitness, population.champion_f()[0]);
    learned.evaluations = population.get_problem().get_fevals();
    learned.ok = std::isfinite(learned.score);
    if (!learned.ok) learned.failure = "its best gait scored " + std::to_string(learned.score);
  } catch (const std::exception& e) {
    learned.ok = false;
    learned.failure = e.what();
  }
  learned.seconds = secondsSince(start);
  return learned;
}

}  // namespace hormodular::bodies
