// SPDX-License-Identifier: GPL-3.0-or-later
// An evolution run stopped after its first checkpoint and resumed, against the run made in one go.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"

namespace hormodular::testing {

// Runs `c` in `dir` for one generation, then resumes it for the rest of c.generations, as a run
// stopped after its first checkpoint would be (pretending the planned run was longer: run.json's
// generations are rewritten before the resume).
inline EvolutionRun runInTwoParts(const std::filesystem::path& dir, const std::filesystem::path& robot,
                                  EvolutionConfig c) {
  const unsigned planned = c.generations;
  c.generations = 1;
  EvolutionRun::create(dir, robot, c, false, pagmo::bfe(ThreadEvaluator{2})).run();
  std::string runJson = readTextFile(dir / "run.json");
  const std::string one = "\"generations\": 1";
  runJson.replace(runJson.find(one), one.size(), "\"generations\": " + std::to_string(planned));
  writeFileAtomically(dir / "run.json", runJson);
  auto resumed = EvolutionRun::resume(dir, pagmo::bfe(ThreadEvaluator{1}));
  EXPECT_EQ(resumed.generation(), 1u);
  resumed.run();
  return resumed;
}

// The resumed run's log and best gait are the uninterrupted run's, bit for bit.
inline void expectSameRun(const EvolutionRun& resumed, const EvolutionRun& whole, const std::string& what) {
  EXPECT_EQ(resumed.best(), whole.best()) << what;
  ASSERT_EQ(resumed.log().size(), whole.log().size()) << what;
  for (size_t g = 0; g < whole.log().size(); ++g) {
    EXPECT_EQ(resumed.log()[g].best, whole.log()[g].best) << what << ", generation " << g;
    EXPECT_EQ(resumed.log()[g].mean, whole.log()[g].mean) << what << ", generation " << g;
    EXPECT_EQ(resumed.log()[g].evaluations, whole.log()[g].evaluations) << what << ", generation " << g;
  }
}

}  // namespace hormodular::testing
