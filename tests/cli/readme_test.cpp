// SPDX-License-Identifier: GPL-3.0-or-later
// Every ```console block of README.md and of the guides in docs/ is run, and what the program prints
// must be what the page shows (one test per page). A block is a list of "$ command" lines, each followed by the output
// it prints (stdout and stderr together, as on a terminal). Commands run in a scratch folder that sees the repository's
// robots/, gaits/, studies/ and tests/ (so README paths work and nothing is written into the checkout);
// `build/hormodular` is this build's binary (also for the bench/ scripts, through
// HORMODULAR_BINARY). Files a block writes under docs/ must equal the repository's copies byte for
// byte (the README's pictures).
//
// In the README, on the lines right before a block's ```console fence:
//   <!-- readme-test: skip REASON -->    the block is not run (long runs, background processes,
//                                        output that depends on the machine)
//   <!-- readme-test: varies PREFIX -->  an output line starting with PREFIX is compared up to the
//                                        prefix only (wall and CPU times); may be repeated
// Inside a block, an output line that is just "…" stands for any number of lines.
//
// When the program's output changes on purpose, the failure message prints the real output of the
// command; paste it into the README block (keeping its "…" elisions), or mark the block.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = HORMODULAR_SOURCE_DIR;
const std::string kSkip = "<!-- readme-test: skip";
const std::string kVaries = "<!-- readme-test: varies ";
const std::string kEllipsis = "…";

struct Command {
  int line = 0;  // in README.md
  std::string text;
  std::vector<std::string> expected;
};

struct ConsoleBlock {
  int line = 0;  // of the ```console fence
  bool skip = false;
  std::vector<std::string> varyingPrefixes;
  std::vector<Command> commands;
};

std::string markerArgument(const std::string& line, const std::string& marker) {
  std::string rest = line.substr(marker.size());
  const auto end = rest.rfind("-->");
  rest = rest.substr(0, end);
  while (!rest.empty() && rest.back() == ' ') rest.pop_back();
  if (rest.size() >= 2 && rest.front() == '"' && rest.back() == '"') rest = rest.substr(1, rest.size() - 2);
  return rest;
}

std::vector<ConsoleBlock> consoleBlocks(const fs::path& readme) {
  std::ifstream in(readme);
  const std::string name = fs::relative(readme, kSource).string();
  std::vector<ConsoleBlock> blocks;
  ConsoleBlock pending;
  bool inConsole = false, inOtherFence = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (inConsole) {
      if (line.rfind("```", 0) == 0) {
        inConsole = false;
        blocks.push_back(pending);
        pending = {};
      } else if (line.rfind("$ ", 0) == 0) {
        pending.commands.push_back({number, line.substr(2), {}});
      } else if (!pending.commands.empty()) {
        pending.commands.back().expected.push_back(line);
      } else {
        ADD_FAILURE() << name << ":" << number << ": console output before any \"$ command\" line";
      }
    } else if (inOtherFence) {
      if (line.rfind("```", 0) == 0) inOtherFence = false;
    } else if (line == "```console") {
      inConsole = true;
      pending.line = number;
    } else if (line.rfind("```", 0) == 0) {
      inOtherFence = true;
      pending = {};
    } else if (line.rfind(kSkip, 0) == 0) {
      pending.skip = true;
    } else if (line.rfind(kVaries, 0) == 0) {
      pending.varyingPrefixes.push_back(markerArgument(line, kVaries));
    } else if (!line.empty()) {
      pending = {};  // markers belong to the block right after them
    }
  }
  EXPECT_FALSE(inConsole) << name << ": a ```console block is not closed";
  return blocks;
}

struct Output {
  int exitCode = -1;
  std::vector<std::string> lines;
};

Output runInShell(const std::string& command, const fs::path& folder) {
  const std::string shell = "cd '" + folder.string() + "' && " + command + " 2>&1";
  Output out;
  FILE* pipe = ::popen(shell.c_str(), "r");
  if (!pipe) return out;
  std::string text;
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  out.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) out.lines.push_back(line);
  return out;
}

bool lineMatches(const std::string& expected, const std::string& actual, const std::vector<std::string>& varying) {
  for (const auto& prefix : varying)
    if (expected.rfind(prefix, 0) == 0) return actual.rfind(prefix, 0) == 0;
  return expected == actual;
}

// Expected lines against actual ones; "…" matches any run of lines (including none).
bool matches(const std::vector<std::string>& expected, size_t e, const std::vector<std::string>& actual, size_t a,
             const std::vector<std::string>& varying) {
  if (e == expected.size()) return a == actual.size();
  if (expected[e] == kEllipsis) {
    for (size_t skip = a; skip <= actual.size(); ++skip)
      if (matches(expected, e + 1, actual, skip, varying)) return true;
    return false;
  }
  return a < actual.size() && lineMatches(expected[e], actual[a], varying) &&
         matches(expected, e + 1, actual, a + 1, varying);
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A folder in which README paths work: the repository's inputs are linked, outputs stay here.
fs::path scratchFolder() {
  const fs::path dir = fs::temp_directory_path() / ("hormodular-readme-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "docs/img");
  for (const char* input : {"robots", "gaits", "tests", "scenarios", "bench", "studies"})
    fs::create_directory_symlink(kSource / input, dir / input);
  return dir;
}

// README.md and every guide in docs/.
std::vector<std::string> pages() {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(kSource / "docs"))
    if (entry.path().extension() == ".md") out.push_back("docs/" + entry.path().filename().string());
  std::sort(out.begin(), out.end());
  out.insert(out.begin(), "README.md");
  return out;
}

class ConsoleExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(ConsoleExamples, ShowWhatTheProgramPrints) {
  const std::string page = GetParam();
  const auto blocks = consoleBlocks(kSource / page);
  const std::string binary = HORMODULAR_BINARY;
  ::setenv("HORMODULAR_BINARY", binary.c_str(), 1);  // what the bench/ scripts run
  for (const auto& block : blocks) {
    if (block.skip) continue;
    const fs::path dir = scratchFolder();
    for (const auto& command : block.commands) {
      SCOPED_TRACE(page + ":" + std::to_string(command.line) + ": $ " + command.text);
      std::string shell = command.text;
      if (shell.rfind("build/hormodular ", 0) == 0)
        shell = binary + shell.substr(std::string("build/hormodular").size());
      const Output actual = runInShell(shell, dir);
      EXPECT_TRUE(matches(command.expected, 0, actual.lines, 0, block.varyingPrefixes))
          << "the page shows:\n"
          << joined(command.expected) << "the program printed (exit code " << actual.exitCode << "):\n"
          << joined(actual.lines);
      const bool showsAnError = std::any_of(command.expected.begin(), command.expected.end(), [](const std::string& l) {
        return l.find("error: ") != std::string::npos;
      });
      if (showsAnError) {
        EXPECT_EQ(actual.exitCode, 1) << "the page shows an error: the program exits 1 on errors";
      } else {
        EXPECT_EQ(actual.exitCode, 0) << "the page shows no error";
      }
    }
    for (const auto& entry : fs::recursive_directory_iterator(dir / "docs")) {
      if (!entry.is_regular_file()) continue;
      const fs::path relative = fs::relative(entry.path(), dir);
      SCOPED_TRACE(page + ":" + std::to_string(block.line) + ": the block wrote " + relative.string());
      ASSERT_TRUE(fs::exists(kSource / relative)) << "the repository has no " << relative;
      EXPECT_TRUE(readBytes(entry.path()) == readBytes(kSource / relative))
          << relative << " differs from the repository's";
    }
    fs::remove_all(dir);
  }
}

INSTANTIATE_TEST_SUITE_P(Pages, ConsoleExamples, ::testing::ValuesIn(pages()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name;
                           for (const char c : info.param)
                             name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

// The pages and the guides hold the examples: none may lose them all unnoticed.
TEST(Readme, ThePagesHoldTheirConsoleExamples) {
  std::size_t run = 0;
  for (const auto& page : pages()) {
    const auto blocks = consoleBlocks(kSource / page);
    for (const auto& block : blocks) run += block.skip ? 0 : block.commands.size();
  }
  EXPECT_GE(run, 25u);
  EXPECT_GE(consoleBlocks(kSource / "README.md").size(), 1u);
  for (const char* guide : {"docs/cli.md", "docs/hormones.md", "docs/simulation.md", "docs/terrain.md"})
    EXPECT_GE(consoleBlocks(kSource / guide).size(), 2u) << guide;
}

// GitHub's anchor of a heading: lower case, only letters, digits, spaces, hyphens and underscores
// kept (so "§3" is "3" and backticks go), spaces as hyphens.
std::string headingAnchor(const std::string& heading) {
  std::string anchor;
  for (unsigned char c : heading) {
    if (c >= 0x80) continue;  // "§", "…", "–": not letters GitHub keeps (our headings use no others)
    if (std::isalnum(c) || c == '-' || c == '_')
      anchor += static_cast<char>(std::tolower(c));
    else if (c == ' ')
      anchor += '-';
  }
  return anchor;
}

// Every heading's anchor in a page (outside fenced blocks); a repeated one also as "-1", "-2".
std::vector<std::string> anchorsOf(const fs::path& page) {
  std::ifstream in(page);
  std::vector<std::string> anchors;
  bool fenced = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const size_t text = line.find_first_not_of('#');
    if (text == std::string::npos || line[text] != ' ') continue;
    const std::string base = headingAnchor(line.substr(text + 1));
    std::string anchor = base;
    for (int n = 1; std::find(anchors.begin(), anchors.end(), anchor) != anchors.end(); ++n)
      anchor = base + "-" + std::to_string(n);
    anchors.push_back(anchor);
  }
  return anchors;
}

// A newcomer follows every link of the README and the guides to a file in the repository, and every
// #anchor to a heading of its page.
TEST(Readme, EveryLinkLeadsToAFileAndEveryAnchorToAHeading) {
  std::size_t checked = 0;
  for (const auto& page : pages()) {
    std::ifstream in(kSource / page);
    bool fenced = false;
    int number = 0;
    for (std::string line; std::getline(in, line);) {
      ++number;
      if (line.rfind("```", 0) == 0) fenced = !fenced;
      if (fenced) continue;
      for (size_t at = line.find("]("); at != std::string::npos; at = line.find("](", at + 2)) {
        const size_t end = line.find(')', at + 2);
        if (end == std::string::npos) break;
        const std::string target = line.substr(at + 2, end - at - 2);
        if (target.empty() || target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
        const size_t hash = target.find('#');
        const std::string file = target.substr(0, hash);
        const fs::path resolved =
            file.empty() ? kSource / page : (kSource / fs::path(page).parent_path() / file).lexically_normal();
        const std::string where = page + ":" + std::to_string(number) + ": " + target;
        ++checked;
        ASSERT_TRUE(fs::exists(resolved)) << where << " leads to no file";
        if (hash == std::string::npos) continue;
        const auto anchors = anchorsOf(resolved);
        EXPECT_TRUE(std::find(anchors.begin(), anchors.end(), target.substr(hash + 1)) != anchors.end())
            << where << ": no such heading in " << resolved.filename().string();
      }
    }
  }
  EXPECT_GE(checked, 30u);
  EXPECT_EQ(headingAnchor("§8.5 Module links: hormone frames"), "85-module-links-hormone-frames");
  EXPECT_EQ(headingAnchor("`--module thesis|futaba-s3003`"), "--module-thesisfutaba-s3003");
}

// The matcher itself, so that a README block cannot pass by accident.
TEST(Readme, OutputMatching) {
  const std::vector<std::string> none;
  EXPECT_TRUE(matches({"a", "b"}, 0, {"a", "b"}, 0, none));
  EXPECT_FALSE(matches({"a", "b"}, 0, {"a", "b", "c"}, 0, none));
  EXPECT_FALSE(matches({"a", "b"}, 0, {"a"}, 0, none));
  EXPECT_FALSE(matches({"a", "b"}, 0, {"a", "c"}, 0, none));
  EXPECT_TRUE(matches({"a", kEllipsis, "d"}, 0, {"a", "b", "c", "d"}, 0, none));
  EXPECT_TRUE(matches({"a", kEllipsis, "d"}, 0, {"a", "d"}, 0, none));
  EXPECT_FALSE(matches({"a", kEllipsis, "d"}, 0, {"a", "b"}, 0, none));
  EXPECT_TRUE(matches({"  wall   1 s"}, 0, {"  wall   2 s"}, 0, {"  wall"}));
  EXPECT_FALSE(matches({"  wall   1 s"}, 0, {"  speed  2 s"}, 0, {"  wall"}));
}

}  // namespace
