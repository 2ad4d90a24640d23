// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/cli_main.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <regex>
#include <sstream>
#include <vector>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/plugins.hpp"

namespace hormodular::cli {

void printDiagnostics(const Diagnostics& diagnostics) {
  for (const auto& d : diagnostics) std::cerr << d.format() << "\n";
}

PreparedRun prepareRun(const RunCli& args) {
  return printingNotes([&](Diagnostics* notes) { return prepareRun(args, notes); });
}

// CLI11's wording in ours: an option given twice ("--fps: At Most 1 required but received 2"), words
// the command does not take (listed last first), a missing argument or value, options that need or
// exclude each other. A parse error we have no wording for keeps CLI11's text.
std::string parseErrorText(const CLI::ParseError& e) {
  const std::string text = e.what();
  std::smatch m;
  auto matches = [&](const char* pattern) { return std::regex_match(text, m, std::regex(pattern)); };
  auto named = [](const std::string& name) { return name.starts_with("-") ? name : "<" + name + ">"; };
  if (matches("(-[-a-zA-Z0-9]+): At Most 1 required but received ([0-9]+)"))
    return m[1].str() + ": given " + m[2].str() + " times; give it once";
  const std::string extras = "The following arguments were not expected: ";
  const std::string extra = "The following argument was not expected: ";
  if (text.rfind(extra, 0) == 0) return "this command does not take: " + text.substr(extra.size());
  if (text.rfind(extras, 0) == 0) {
    std::istringstream words(text.substr(extras.size()));
    std::vector<std::string> list{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    std::string inOrder;
    for (auto w = list.rbegin(); w != list.rend(); ++w) inOrder += (inOrder.empty() ? "" : " ") + *w;
    return "this command does not take: " + inOrder;
  }
  if (matches("(-[-a-zA-Z0-9]+): [0-9]+ required \\S+ missing")) return m[1].str() + ": needs a value after it";
  if (matches("([^ ]+): [0-9]+ required \\S+ missing") || matches("([^ ]+) is required"))
    return named(m[1].str()) + " is missing: the command needs it";
  if (matches("A subcommand is required") || matches("Requires at least 1 subcommands.*"))
    return "no subcommand given: name one of the commands --help lists";
  if (matches("(-[-a-zA-Z0-9]+): At least ([0-9]+) required but received ([0-9]+)"))
    return m[1].str() + ": needs at least " + m[2].str() + " values, got " + m[3].str();
  if (matches("Expected exactly ([0-9]+) arguments to (.+), got ([0-9]+)"))
    return named(m[2].str()) + ": takes " + m[1].str() + " values, got " + m[3].str();
  if (matches("([^ ]+) requires ([^ ]+)")) return m[1].str() + " needs " + m[2].str() + " as well";
  if (matches("([^ ]+) excludes ([^ ]+)")) return m[1].str() + " and " + m[2].str() + " cannot be given together";
  return text;
}

namespace {
// This process' rank as mpirun's environment gives it, before MPI starts (0 outside an MPI job):
// under mpirun every rank parses the same command line and meets the same error, and rank 0
// alone says what is wrong.
int launcherRank() {
  for (const char* variable : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* value = std::getenv(variable)) return std::atoi(value);
  return 0;
}
}  // namespace

PluginArguments takePluginArguments(int argc, char** argv) {
  PluginArguments taken;
  int i = 0;
  if (argc > 0) taken.rest.push_back(argv[i++]);
  const std::string flag = "--plugin";
  for (; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == flag) {
      if (i + 1 >= argc || argv[i + 1][0] == '-') {
        taken.error = flag + ": needs a plugin file after it";
        break;
      }
      if (argv[i + 1][0] == '\0') {
        taken.error = flag + ": the value is empty";
        break;
      }
      taken.plugins.emplace_back(argv[++i]);
    } else if (word.starts_with(flag + "=")) {
      taken.plugins.push_back(word.substr(flag.size() + 1));
      if (taken.plugins.back().empty()) taken.error = flag + ": the value is empty";
    } else {
      break;
    }
  }
  for (; i < argc; ++i) taken.rest.push_back(argv[i]);
  taken.rest.push_back(nullptr);
  return taken;
}

bool loadPlugins(const std::vector<std::string>& plugins) {
  try {
    loadPluginsFromEnvironment();
    for (const auto& plugin : plugins) loadPlugin(plugin);
  } catch (const Error& e) {
    if (launcherRank() == 0) std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  return true;
}

void prepareApp(CLI::App& app) {
  app.set_version_flag("--version", std::string("hormodular ") + HORMODULAR_VERSION);
  // Taken off the command line before parsing (takePluginArguments): listed here for --help.
  static std::vector<std::string> documented;
  app.add_option("--plugin", documented,
                 "A plugin (a shared library of gait models, terrains, fitness measures, algorithms or "
                 "protocols) to load first; before the subcommand, may be given several times; "
                 "HORMODULAR_PLUGINS=FILE:FILE too");
  app.require_subcommand(1);
}

int runCommandLine(CLI::App& app, int argc, char** argv) {
  // A reader that went away (ffmpeg, gnuplot, `| head`) is an error where we write, never a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  applyOptionRules(app);
  // Errors only one rank knows are printed where they happen.
  const bool quiet = launcherRank() != 0;
  try {
    app.parse(argc, argv);
  } catch (const ErrorAlreadyReported&) {
    return 1;
  } catch (const CLI::ValidationError& e) {  // a value the option does not take: our errors' form
    if (!quiet) std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return quiet ? 0 : app.exit(e);  // --help, --version
    // Every other parse error in our errors' form and with our exit code (CLI11's own are 105–114).
    if (!quiet) std::cerr << "error: " << parseErrorText(e) << "\n(run with --help for the options)\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {  // a link loop, a device: the path and the reason
    if (!quiet)
      std::cerr << "error: " << (e.path1().empty() ? "" : e.path1().string() + ": ")
                << (e.code() ? e.code().message() : std::string(e.what())) << "\n";
    return 1;
  } catch (const Error& e) {
    if (!quiet) std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    if (!quiet) std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace hormodular::cli
