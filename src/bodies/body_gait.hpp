// SPDX-License-Identifier: GPL-3.0-or-later
// A body's gait, learned: the gait evolution's inner search over one body (docs/bodies.md).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "bodies/body_evolution.hpp"
#include "hormodular/hormones/keyed_gait.hpp"

namespace hormodular::bodies {

struct LearnedGait {
  bool ok = false;
  std::string failure;
  double score = 0;  // displayed (cm/s for speed)
  unsigned long evaluations = 0;
  KeyedGait gait;
  double seconds = 0, buildSeconds = 0;
};

// The inner search for `body` (its robot XML; `name` for messages), seeded with `seed`. `inherited`
// (a parent's gait as gaitJson gives it) starts one individual of the first population: each key
// the two bodies share takes the parent's parameters, the others are drawn. Never throws for a body
// that cannot be built or discovered: the result says why.
LearnedGait learnGait(const std::string& robotXml, const std::string& name, const BodyEvolutionConfig& config,
                      std::uint64_t seed, const nlohmann::json* inherited);

// A keyed gait as the database holds it, and back (a tree-protocol gait of `gaitModel`, for `robotName`).
nlohmann::json gaitJson(const KeyedGait& gait);
KeyedGait keyedGaitOf(const nlohmann::json& gait, const std::string& gaitModel, const std::string& robotName);

// One body's evaluation as a message (for threads and MPI ranks alike): the run's options, the
// body, its inner search's seed and what it inherits; and its result.
nlohmann::json bodyTask(const BodyEvolutionConfig& config, const std::string& robotXml, const std::string& name,
                        std::uint64_t seed, const nlohmann::json* inherited);
// Runs a task: {"ok", "failure", "score", "evaluations", "seconds", "build_seconds", "gait"}.
nlohmann::json evaluateBodyTask(const nlohmann::json& task);

}  // namespace hormodular::bodies
