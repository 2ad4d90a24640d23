// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve/pareto_front.hpp"

#include <algorithm>
#include <pagmo/utils/hypervolume.hpp>
#include <pagmo/utils/multi_objective.hpp>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace fs = std::filesystem;

std::vector<std::size_t> frontMembers(const pagmo::population& population) {
  const auto& f = population.get_f();
  if (f.empty()) return {};
  const auto sorted = pagmo::fast_non_dominated_sorting(f);
  std::vector<std::size_t> front;
  for (const auto i : std::get<0>(sorted).front()) front.push_back(i);
  // By the first objective, then the others, then the index: the same order on every machine.
  std::sort(front.begin(), front.end(),
            [&](std::size_t a, std::size_t b) { return f[a] != f[b] ? f[a] < f[b] : a < b; });
  front.erase(std::unique(front.begin(), front.end(), [&](std::size_t a, std::size_t b) { return f[a] == f[b]; }),
              front.end());
  return front;
}

std::vector<double> shownScores(const pagmo::vector_double& f, const std::vector<Fitness>& objectives) {
  std::vector<double> shown;
  for (std::size_t k = 0; k < objectives.size(); ++k) shown.push_back(displayedScore(objectives[k], f.at(k)));
  return shown;
}

double frontHypervolume(const std::vector<pagmo::vector_double>& front, const std::vector<Fitness>& objectives) {
  // pagmo minimises: a higher-is-better score enters negated, its reference too.
  std::vector<double> reference;
  for (const Fitness& o : objectives) {
    const FitnessMeasure& m = o.definition();
    reference.push_back(m.lowerIsBetter() ? m.frontReference() : -m.frontReference());
  }
  std::vector<pagmo::vector_double> points;
  for (const auto& f : front) {
    pagmo::vector_double p;  // pagmo's objective, minimised, in the shown unit
    for (std::size_t k = 0; k < objectives.size(); ++k)
      p.push_back(f.at(k) * objectives[k].definition().displayScale());
    bool counts = true;
    for (std::size_t k = 0; k < p.size(); ++k) counts = counts && p[k] < reference[k];
    if (counts) points.push_back(p);
  }
  if (points.empty()) return 0;
  return pagmo::hypervolume(points, true).compute(reference);
}

namespace {

// A front folder as writeFront() leaves it: member folders 1, 2, … of gait files (.txt) and a
// .genotype each. Anything else is someone's, and is never removed.
void requireOnlyAFront(const fs::path& front) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(front, ec))) return;
  const auto foreign = [&](const fs::path& what) {
    return Error({what.string(), 0}, "is not a file the run's front holds: a run rewrites " + front.string() +
                                         " after every generation; move it elsewhere");
  };
  if (!fs::is_directory(fs::symlink_status(front, ec))) throw foreign(front);
  for (const auto& member : fs::directory_iterator(front)) {
    const std::string name = member.path().filename().string();
    if (!member.is_directory(ec) || member.is_symlink(ec) || name.empty() ||
        !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw foreign(member.path());
    for (const auto& file : fs::directory_iterator(member.path())) {
      const std::string extension = file.path().extension().string();
      if (!file.is_regular_file(ec) || file.is_symlink(ec) || (extension != ".txt" && extension != ".genotype"))
        throw foreign(file.path());
    }
  }
}

}  // namespace

void removeFront(const fs::path& folder) {
  const std::string front = kFrontFolder;
  const fs::path folders[] = {folder / front, folder / (front + ".new"), folder / (front + ".old")};
  for (const fs::path& f : folders) requireOnlyAFront(f);
  std::error_code ec;
  for (const fs::path& f : folders) fs::remove_all(f, ec);
}

void writeFront(const fs::path& folder, const GaitProblem& problem, const pagmo::population& population) {
  const auto& objectives = problem.evaluation().objectives;
  const fs::path fresh = folder / (std::string(kFrontFolder) + ".new"),
                 old = folder / (std::string(kFrontFolder) + ".old");
  std::error_code ec;
  requireOnlyAFront(folder / kFrontFolder);
  requireOnlyAFront(old);
  requireOnlyAFront(fresh);
  fs::remove_all(fresh, ec);  // a killed write's: the run's own
  std::ostringstream csv;
  csv << "member";
  for (const Fitness& o : objectives) csv << ',' << fitnessSpec(o);
  csv << ",gaits\n";
  const auto members = frontMembers(population);
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto& x = population.get_x()[members[k]];
    const std::string name = std::to_string(k + 1);
    KeyedGait keyed = problem.keyedGait(x);
    writeKeyedGait(keyed, fresh / name, GaitFolderKind::Run);
    writeGenotype(problem.moduleGenotype(x), fresh / name / "gait.genotype");
    csv << name;
    for (const double s : shownScores(population.get_f()[members[k]], objectives)) csv << ',' << formatNumber(s);
    csv << ',' << kFrontFolder << '/' << name << "\n";
  }
  fs::remove_all(old, ec);
  if (fs::exists(folder / kFrontFolder)) fs::rename(folder / kFrontFolder, old);
  fs::rename(fresh, folder / kFrontFolder);
  fs::remove_all(old, ec);
  writeFileAtomically(folder / kFrontFile, csv.str());
}

}  // namespace hormodular
