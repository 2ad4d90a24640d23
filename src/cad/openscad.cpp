// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/cad/openscad.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "hormodular/error.hpp"

namespace hormodular::cad {

namespace fs = std::filesystem;

namespace {

std::string shellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

std::optional<fs::path> findOpenscad() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "openscad";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

void renderStl(const fs::path& openscad, const fs::path& scad, const fs::path& stl) {
  const fs::path temporary = stl.parent_path() / (stl.stem().string() + ".tmp-" + std::to_string(::getpid()) + ".stl");
  const std::string command = shellQuote(openscad.string()) + " -o " + shellQuote(temporary.string()) + " " +
                              shellQuote(scad.string()) + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) throw Error({scad.string(), 0}, "cannot run openscad");
  std::string log;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) log += buffer;
  const int status = ::pclose(pipe);
  std::error_code ignored;
  if (status != 0 || !fs::exists(temporary)) {
    fs::remove(temporary, ignored);
    throw Error({scad.string(), 0}, "openscad failed:\n" + log);
  }
  fs::rename(temporary, stl);
}

}  // namespace hormodular::cad
