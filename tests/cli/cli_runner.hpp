// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the real binary, as a user would: exit code and everything it printed.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace hormodular::testing {

struct CliResult {
  int exitCode = -1;
  std::string out;  // stdout and stderr
};

inline CliResult runShell(const std::string& shellCommand) {
  const std::string command = shellCommand + " 2>&1";
  CliResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string quoted(const std::string& path) {
  return "'" + path + "'";
}

inline CliResult runCli(const std::string& args) {
  return runShell(quoted(HORMODULAR_BINARY) + " " + args);
}

// A file's bytes ("" when it cannot be read), and a file written with exactly these bytes.
inline std::string readAll(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void writeAll(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

// A fresh folder of the test's own under the system's temporary folder, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "hormodular-test")
      : path_(std::filesystem::temp_directory_path() /
              (prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

// Starts `program arguments…` (its output thrown away), waits until `ready()` or the program ends,
// and kills it with SIGKILL: a run stopped as a power cut would stop it. True when it was killed,
// false when it ended first.
inline bool killWhen(const std::string& program, const std::vector<std::string>& arguments,
                     const std::function<bool()>& ready) {
  const pid_t child = ::fork();
  if (child == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  while (!ready()) {
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child) return false;
    ::usleep(5000);
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  return true;
}

}  // namespace hormodular::testing
