// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular study STUDY.json -o DIR [--resume] and hormodular study report DIR (docs/studies.md).
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/evolve_cli.hpp"
#include "cli/number_option.hpp"
#include "evolve/mpi.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "study/study_definition.hpp"
#include "study/study_report.hpp"
#include "study/study_runner.hpp"

namespace hormodular::cli {

namespace {

struct StudyArgs {
  std::string file;
  std::string out;
  bool resume = false;
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  bool mpi = false;
};

struct ReportArgs {
  std::string folder;
  std::string out;
  bool json = false;
};

// One line per generation on a terminal (rewritten in place), one per finished run otherwise.
void showProgress(const study::StudyProgress& p) {
  const bool tty = ::isatty(2);
  if (!tty && !p.runFinished) return;
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "cells " << p.cellsDone << "/" << p.cells << ", runs " << p.runsDone
       << "/" << p.runs << " done; " << p.cell << " seed " << p.seed;
  if (p.bodies > 0)
    line << " body " << p.bodiesDone << "/" << p.bodies << " batch " << p.generation.generation << "/" << p.generations;
  else
    line << " generation " << p.generation.generation << "/" << p.generations;
  line << " best " << p.generation.best << " cm/s; ETA " << durationText(p.etaSeconds);
  if (tty)
    std::cerr << "\r\033[K" << line.str() << (p.runFinished && p.runsDone == p.runs ? "\n" : "") << std::flush;
  else
    std::cerr << line.str() << "\n";
}

void runStudyCommand(const StudyArgs& args) {
  if (args.out.empty()) throw Error("-o DIR: the study folder is missing");
  const int rank = startRanks(args.mpi);
  // Every rank reads the study, so that all agree on a bad file: rank 0 reports it, all stop.
  std::optional<study::StudyDefinition> definition;
  try {
    definition.emplace(study::readStudyFile(args.file));
  } catch (const std::exception& e) {
    if (!args.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  // A body cell's runs go to threads: refused before any rank serves or anything is written.
  if (args.mpi && definition && !definition->bodyCells.empty()) {
    const Error refusal({args.file, 0},
                        "--mpi: a study with body cells (\"bodies\") runs on threads; run it "
                        "without --mpi (--workers N)");
    stopRanksAfterReporting(rank, refusal);
  }
  if (rank != 0) {
    serveAsWorker(rank,
                  [&] { runMpiWorker([&](unsigned run) { return pagmo::problem(definition->problemOfRun(run)); }); });
    return;
  }
  try {
    study::StudyRunOptions options;
    // Once the folder is the study's: a refused folder gets its error alone.
    options.started = [&] {
      std::cerr << "study " << definition->name << ": " << definition->cells.size() << " cells x "
                << definition->seeds.size() << " seeds, " << definition->base.algorithm << " population "
                << definition->base.population << ", " << definition->base.generations << " generations of "
                << definition->base.evaluationTime << " s, "
                << (definition->bodyCells.empty()
                        ? ""
                        : std::to_string(definition->bodyCells.size()) + " of them body cells, ")
                << (args.mpi ? std::string("MPI ranks") : std::to_string(args.workers) + " worker thread(s)") << "\n";
    };
    options.resume = args.resume;
    options.bodyWorkers = args.workers;
    options.progress = showProgress;
    options.note = [](const std::string& note) { std::cerr << (::isatty(2) ? "\r\033[K" : "") << note << "\n"; };
    const pagmo::bfe threads(ThreadEvaluator{args.workers, nullptr});
    study::runStudy(
        *definition, args.out,
        [&](std::size_t run) { return args.mpi ? pagmo::bfe(MpiEvaluator{static_cast<unsigned>(run)}) : threads; },
        options);
    std::cerr << (::isatty(2) ? "\r\033[K" : "");
    std::cout << study::reportText(study::readStudyReport(args.out));
    std::cout << "study folder " << args.out << ": study.sqlite, study.json, runs/ (report: hormodular study report "
              << args.out << ")\n";
  } catch (const std::exception& e) {
    if (!args.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (args.mpi) mpiStop();
}

bool isReportFile(const std::string& name) {
  return name == "report.txt" || name == "report.json" || name == "speeds.png" ||
         (name.rfind("fitness-", 0) == 0 && name.size() > 12 && name.substr(name.size() - 4) == ".png");
}

void runReportCommand(const ReportArgs& args) {
  const study::StudyReport report = study::readStudyReport(args.folder);
  // The report folder is checked before anything is printed or drawn.
  std::optional<OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, ".hormodular-study-report", isReportFile);
  const std::string text = study::reportText(report);
  const std::string json = study::reportJson(report).dump(2) + "\n";
  std::cout << (args.json ? json : text);
  if (!folder) return;
  const auto& temporary = folder->temporaryPath();
  writeFileAtomically(temporary / "report.txt", text);
  writeFileAtomically(temporary / "report.json", json);
  std::vector<std::filesystem::path> plots;
  try {
    plots = study::writeReportPlots(report, temporary);
  } catch (const Error& e) {
    std::cerr << "note: no plots: " << e.what() << "\n";
  }
  folder->commit();
  std::cerr << "report folder " << args.out << ": report.txt, report.json";
  for (const auto& plot : plots) std::cerr << ", " << plot.filename().string();
  std::cerr << "\n";
}

}  // namespace

void registerStudyCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("study", kStudySummary);
  sub->footer(
      "New study:  hormodular study STUDY.json -o DIR        (the grid of runs, docs/studies.md)\n"
      "Continue:   hormodular study STUDY.json -o DIR --resume   (after an interruption, even kill -9)\n"
      "Cluster:    mpirun -n K hormodular study STUDY.json -o DIR --mpi\n"
      "Report:     hormodular study report DIR [--json] [-o REPORT_DIR]");
  auto args = std::make_shared<StudyArgs>();
  sub->add_option("study", args->file,
                  "Study file (JSON): robots, gait models, terrains, seeds, evolve, options, bodies")
      ->check(existingFile());
  sub->add_option("-o,--out", args->out, "Study folder: study.sqlite, study.json and runs/CELL/SEED/");
  sub->add_flag("--resume", args->resume,
                "Continue the study in DIR: finished runs are kept, one in progress resumes from its checkpoint");
  addNumberOption(sub, "--workers", args->workers, NumberRule::wholeBetween(1, 1024),
                  "Evaluation threads (default: all cores)");
  sub->add_flag("--mpi", args->mpi, "Spread evaluations over MPI ranks (run under mpirun; rank 0 runs the study)");
  auto* report = sub->add_subcommand("report", "Statistics and plots of a study: medians, quartiles, Mann-Whitney U");
  auto reportArgs = std::make_shared<ReportArgs>();
  report->add_option("folder", reportArgs->folder, "Study folder (holding study.sqlite)")->required();
  report->add_flag("--json", reportArgs->json, "Print the report as JSON instead of text");
  report->add_option("-o,--out", reportArgs->out,
                     "Also write report.txt, report.json, fitness-ROBOT.png and speeds.png into this folder");
  report->callback([reportArgs] { runReportCommand(*reportArgs); });
  sub->callback([args, sub, report] {
    if (report->parsed()) {
      for (const CLI::Option* option : sub->get_options())
        if (option->count() > 0)
          throw Error(option->get_name() + ": study report takes only its folder, --json and -o");
      return;
    }
    if (args->file.empty()) throw Error("give STUDY.json -o DIR, or report DIR");
    runStudyCommand(*args);
  });
}

}  // namespace hormodular::cli
