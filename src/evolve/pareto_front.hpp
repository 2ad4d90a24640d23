// SPDX-License-Identifier: GPL-3.0-or-later
// The Pareto front of a run of several objectives (evolve --objectives, docs/tasks.md): its
// members, its hypervolume, and its files (front.csv, front/<k>/ gait folders).
#pragma once

#include <filesystem>
#include <pagmo/population.hpp>
#include <string>
#include <vector>

#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/robot/fitness.hpp"

namespace hormodular {

inline constexpr const char* kFrontFile = "front.csv";
inline constexpr const char* kFrontFolder = "front";

// The population's non-dominated members, one per distinct score, by the first objective best first.
std::vector<std::size_t> frontMembers(const pagmo::population& population);
// A member's scores as shown (cm/s for a speed), one per objective, from pagmo's objective vector.
std::vector<double> shownScores(const pagmo::vector_double& f, const std::vector<Fitness>& objectives);
// The area (volume) the front's members dominate in the shown scores, up to each objective's
// FitnessMeasure::frontReference(); members no better than a reference count nothing.
double frontHypervolume(const std::vector<pagmo::vector_double>& front, const std::vector<Fitness>& objectives);
// front.csv and one gait folder per member in `folder`/front (written aside, then swapped in).
// Throws Error, and removes nothing, when front/ holds a file no front writes.
void writeFront(const std::filesystem::path& folder, const GaitProblem& problem, const pagmo::population& population);

// Removes an earlier run's front/ (evolve --force); throws Error, removing nothing, when it holds
// a file no front writes.
void removeFront(const std::filesystem::path& folder);

}  // namespace hormodular
