// SPDX-License-Identifier: GPL-3.0-or-later
// Reading input files, writing outputs and locking run folders: one way each, so every subcommand
// makes the same promises (docs/cli.md "What the program promises"). Numbers: numbers.hpp.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

// Whole file as bytes (an STL mesh, a checkpoint); throws Error naming the file when it cannot be
// read or is not a file (a folder, a socket).
std::string readFileBytes(const std::filesystem::path& file);
// Whole file as text, for every text file hormodular reads: as readFileBytes, without a leading
// UTF-8 byte-order mark (the parsers never see one), and an Error naming file:line for a NUL byte
// (a parser would stop there and silently ignore the rest).
std::string readTextFile(const std::filesystem::path& file);
// An Error naming file:line at the first byte of `text` that is not UTF-8 (an overlong form or a
// surrogate is not either), with `why` in parentheses: "robot files are UTF-8 text". Text we read
// is checked where it is read, never when a name reaches a JSON writer after the run.
void checkUtf8(std::string_view text, const std::string& file, const std::string& why);

// One output file, checked when it is made (before any long work) and written only when complete.
//  - a new or regular file, wherever it is (/dev/shm too), is written to a temporary file beside it
//    and renamed over it, so a reader sees the old or the new content, never a torn one; through a
//    link (/dev/stdout redirected to a file among them), the file the link points to is replaced and
//    the link stays;
//  - "-" (when `allowStandardOutput`), a FIFO, a terminal or another character device are written
//    straight through, as is a socket named as one of this process' descriptors (/dev/stdout,
//    /proc/self/fd/N);
//  - a folder, a link to nothing, a block device, another socket or a missing parent folder is refused.
// Nothing is ever removed but the temporary file this object made.
class OutputFile {
 public:
  explicit OutputFile(std::filesystem::path target, bool allowStandardOutput = false);
  ~OutputFile();
  OutputFile(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile& operator=(OutputFile&&) = delete;

  // Writes `content` and commits it.
  void write(const std::string& content);
  // A file beside the target for another program (ffmpeg, gnuplot) to write into. Made empty here
  // (so it is ours to remove) and keeps the target's extension.
  const std::filesystem::path& temporaryPath();
  // Puts what was written to temporaryPath() in place (renamed, or copied to a stream target).
  void commit();

  const std::filesystem::path& target() const { return target_; }
  bool isStandardOutput() const { return target_ == "-"; }
  bool isStream() const { return stream_; }

 private:
  void writeThrough(const std::string& content);

  std::filesystem::path target_;    // as the user named it
  std::filesystem::path resolved_;  // the file that gets replaced (links followed)
  std::filesystem::path temporary_;
  std::optional<int> descriptor_;  // a stream named as one of this process' descriptors
  bool stream_ = false;
  bool committed_ = false;
};

// A folder of files another program writes (render's PNG frames), made under a temporary name beside
// the target and renamed into place when complete. An existing target is replaced only when it is
// empty or an earlier output of the same kind: it holds `marker` (written here) and otherwise only
// files whose names `ours` accepts. Anything else is refused before work starts.
class OutputFolder {
 public:
  OutputFolder(std::filesystem::path target, std::string marker, bool (*ours)(const std::string& fileName));
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& temporaryPath();  // made empty here
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  void checkReplaceable() const;

  std::filesystem::path target_;
  std::string marker_;
  bool (*ours_)(const std::string&);
  std::filesystem::path temporary_;
};

// A folder of this process' own under the system's temporary folder (PREFIX-XXXXXX), removed with
// everything in it when this object goes: for files no user sees.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& prefix);
  ~TemporaryFolder();
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Shorthand for OutputFile(file).write(content).
void writeFileAtomically(const std::filesystem::path& file, const std::string& content);

// Throws Error when `output` (an existing file, through any link) is one of `inputs`.
void refuseOutputOverInput(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs);

// An advisory lock on a folder (flock on FOLDER/.hormodular.lock, holding the owner's PID). It dies
// with the process; a second process gets an Error naming the holder's PID.
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  // Releases the lock, removing its file when this object made it (a refused run leaves the folder
  // as it found it); a lock file that was there before stays.
  void removeIfCreated();

  static constexpr const char* kFileName = ".hormodular.lock";

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  bool created_ = false;
};

}  // namespace hormodular
