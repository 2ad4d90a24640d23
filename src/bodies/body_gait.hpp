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

// A keyed gait as the database holds it, and back (for `model`'s columns).
nlohmann::json gaitJson(const KeyedGait& gait);

}  // namespace hormodular::bodies
