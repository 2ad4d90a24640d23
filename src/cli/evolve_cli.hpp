// SPDX-License-Identifier: GPL-3.0-or-later
// What `evolve` and `study` (both in hormodular-evolve) share: how long something takes as people
// read it, and how an MPI job starts, serves on its worker ranks and stops on an error.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_main.hpp"
#include "evolve/mpi.hpp"
#include "hormodular/error.hpp"

namespace hormodular::cli {

// "1h02m03s", "4m05s", "6s"; "?" for a time not known.
// A resumed run keeps what run.json says: any option given but `allowed` (and --resume) is an Error
// naming it; `allowedText` says what a resume may still change (" (more --generations allowed)").
inline void refuseOptionsOnResume(CLI::App* sub, const std::string& folder, const std::vector<std::string>& allowed,
                                  const std::string& allowedText = "") {
  for (const CLI::Option* option : sub->get_options()) {
    const std::string& name = option->get_name();
    if (option->count() == 0 || name == "--resume" || std::find(allowed.begin(), allowed.end(), name) != allowed.end())
      continue;
    throw Error(name + ": the run in " + folder +
                " keeps what it was started with (run.json); --resume continues it as it is" + allowedText + ": drop " +
                name);
  }
}

inline std::string durationText(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h";
  if (s >= 60) out << (s % 3600) / 60 << "m";
  out << s % 60 << "s";
  return out.str();
}

// --mpi: joins the job and returns this process' rank; 0 without MPI.
inline int startRanks(bool mpi) {
  if (!mpi) return 0;
  if (!mpiAvailable()) throw Error("--mpi: this build has no MPI");
  return mpiStart(nullptr, nullptr).first;
}

// Rank 0 prints the error before it releases the workers: mpirun aborts the whole job as soon as one
// rank exits non-zero, and would otherwise kill rank 0 before its message is out.
[[noreturn]] inline void stopRanksAfterReporting(int rank, const std::exception& e) {
  if (rank == 0) std::cerr << "error: " << e.what() << std::endl;
  mpiStop();
  throw ErrorAlreadyReported{};
}

// A worker rank evaluates whatever rank 0 sends and writes nothing. An error only it knows stops
// the whole job rather than leave rank 0 waiting for its results.
inline void serveAsWorker(int rank, const std::function<void()>& serve) {
  try {
    serve();
  } catch (const std::exception& e) {
    std::cerr << "error: rank " << rank << ": " << e.what() << "\n";
    mpiAbort(1);
  }
}

}  // namespace hormodular::cli
