// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/files.hpp"

#include <fcntl.h>
#include <locale.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "util/kill_point.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxInputBytes = size_t{256} << 20;

std::string systemError(int code) {
  return std::strerror(code);
}

// Writes all of `text` to `fd`; false (errno set) on failure.
bool writeAll(int fd, const char* data, size_t size) {
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    written += static_cast<size_t>(n);
  }
  return true;
}

// The descriptor a name of this process' own open files stands for (/dev/stdout, /dev/fd/N,
// /proc/self/fd/N), written to directly: a socket there cannot be opened by name.
std::optional<int> ownDescriptor(const fs::path& path) {
  const std::string text = path.lexically_normal().string();
  if (text == "/dev/stdout") return 1;
  if (text == "/dev/stderr") return 2;
  for (const std::string& prefix :
       std::vector<std::string>{"/dev/fd/", "/proc/self/fd/", "/proc/" + std::to_string(::getpid()) + "/fd/"}) {
    if (!text.starts_with(prefix)) continue;
    const std::string digits = text.substr(prefix.size());
    int fd = -1;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), fd);
    if (error == std::errc() && end == digits.data() + digits.size() && !digits.empty()) return fd;
  }
  return std::nullopt;
}

bool isStreamType(mode_t mode) {
  return S_ISFIFO(mode) || S_ISCHR(mode) || S_ISSOCK(mode);
}

std::atomic<unsigned> temporaryCounter{0};

fs::path temporaryBeside(const fs::path& file, const std::string& kind) {
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  return folder / ("." + file.filename().string() + "." + kind + "-" + std::to_string(::getpid()) + "-" +
                   std::to_string(temporaryCounter++) + file.extension().string());
}

}  // namespace

void killPointForTests() {
  static const long target = [] {
    const char* text = std::getenv("HORMODULAR_TEST_KILL_AT");
    return text ? std::strtol(text, nullptr, 10) : 0L;
  }();
  static std::atomic<long> reached{0};
  if (target > 0 && ++reached == target) ::raise(SIGKILL);
}

void checkUtf8(std::string_view text, const std::string& file, const std::string& why) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const size_t size = text.size();
  int line = 1;
  for (size_t i = 0; i < size;) {
    const unsigned char c = bytes[i];
    if (c == '\n') ++line;
    size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool valid = length > 0 && i + length <= size;
    for (size_t k = 1; valid && k < length; ++k) valid = (bytes[i + k] & 0xC0) == 0x80;
    if (valid && length == 2) valid = c >= 0xC2;  // overlong
    if (valid && length == 3) {
      const unsigned cp = ((c & 0x0Fu) << 12) | ((bytes[i + 1] & 0x3Fu) << 6) | (bytes[i + 2] & 0x3Fu);
      valid = cp >= 0x800 && (cp < 0xD800 || cp > 0xDFFF);  // overlong, surrogates
    }
    if (valid && length == 4) {
      const unsigned cp =
          ((c & 0x07u) << 18) | ((bytes[i + 1] & 0x3Fu) << 12) | ((bytes[i + 2] & 0x3Fu) << 6) | (bytes[i + 3] & 0x3Fu);
      valid = cp >= 0x10000 && cp <= 0x10FFFF;
    }
    if (!valid) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      throw Error({file, line}, std::string("byte ") + hex + " is not UTF-8 (" + why + ")");
    }
    i += length;
  }
}

// Only regular files are read, checked before anything is: a FIFO would block the reader and a device
// (/dev/zero) never end.
std::string readFileBytes(const fs::path& file) {
  // O_NONBLOCK: opening a FIFO waits for a writer otherwise; a regular file reads as always.
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw Error({file.string(), 0}, "cannot open: " + systemError(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    const mode_t mode = info.st_mode;
    ::close(fd);
    throw Error({file.string(), 0}, S_ISDIR(mode)    ? "is a folder, not a file"
                                    : S_ISFIFO(mode) ? "is a FIFO, not a file (reading it would wait for a writer)"
                                    : S_ISCHR(mode) || S_ISBLK(mode) ? "is a device, not a file"
                                                                     : "is not a regular file");
  }
  if (static_cast<std::uintmax_t>(info.st_size) > kMaxInputBytes) {
    ::close(fd);
    throw Error({file.string(), 0}, "is larger than 256 MiB: not a file hormodular reads");
  }
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      throw Error({file.string(), 0}, "cannot read: " + systemError(saved));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<size_t>(n));
    if (text.size() > kMaxInputBytes) {  // a file that grows while it is read
      ::close(fd);
      throw Error({file.string(), 0}, "is larger than 256 MiB: not a file hormodular reads");
    }
  }
  ::close(fd);
  return text;
}

std::string readTextFile(const fs::path& file) {
  std::string text = readFileBytes(file);
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    const int line =
        1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
    throw Error({file.string(), line}, "holds a NUL byte: not a text file");
  }
  if (text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);
  return text;
}

OutputFile::OutputFile(fs::path target, bool allowStandardOutput) : target_(std::move(target)) {
  const std::string name = target_.string();
  if (name.empty()) throw Error("an output file name is empty");
  if (name == "-") {
    if (!allowStandardOutput) throw Error({name, 0}, "this output cannot go to standard output; give a file name");
    stream_ = true;
    return;
  }
  struct stat link {};
  if (::lstat(target_.c_str(), &link) != 0) {
    if (errno != ENOENT) throw Error({name, 0}, "cannot write: " + systemError(errno));
    const fs::path folder = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      throw Error({name, 0}, "cannot write: the folder " + folder.string() + " does not exist");
    if (::access(folder.c_str(), W_OK) != 0)
      throw Error({name, 0}, "cannot write in the folder " + folder.string() + ": " + systemError(errno));
    resolved_ = target_;
    return;
  }
  struct stat info {};
  if (::stat(target_.c_str(), &info) != 0) {
    std::error_code ec;
    const fs::path to = fs::read_symlink(target_, ec);
    throw Error({name, 0}, "is a link to " + (ec ? std::string("a missing file") : to.string()) +
                               ", which does not exist; refusing to follow it");
  }
  if (S_ISDIR(info.st_mode)) throw Error({name, 0}, "is a folder; give a file name");
  if (isStreamType(info.st_mode)) {
    descriptor_ = ownDescriptor(target_);
    if (S_ISSOCK(info.st_mode) && !descriptor_)
      throw Error({name, 0}, "is a socket; hormodular writes to a socket only as its standard output (-)");
    stream_ = true;
    return;
  }
  // A regular file is replaced atomically wherever it is, /dev/shm and /dev/stdout redirected to a
  // file among them: appending to it would leave its old content in front.
  if (!S_ISREG(info.st_mode))
    throw Error({name, 0}, "is neither a file, a FIFO nor a terminal; refusing to write to it");
  resolved_ = fs::canonical(target_);
  if (::access(resolved_.parent_path().c_str(), W_OK) != 0)
    throw Error({name, 0},
                "cannot write in the folder " + resolved_.parent_path().string() + ": " + systemError(errno));
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : target_(std::move(other.target_)),
      resolved_(std::move(other.resolved_)),
      temporary_(std::move(other.temporary_)),
      descriptor_(other.descriptor_),
      stream_(other.stream_),
      committed_(other.committed_) {
  other.temporary_.clear();
  other.committed_ = true;
}

OutputFile::~OutputFile() {
  if (!temporary_.empty() && !committed_) ::unlink(temporary_.c_str());
}

const fs::path& OutputFile::temporaryPath() {
  if (!temporary_.empty()) return temporary_;
  const fs::path beside =
      stream_ ? fs::temp_directory_path() / ("hormodular-" + target_.filename().string()) : resolved_;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate = temporaryBeside(beside, "part");
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      temporary_ = candidate;
      return temporary_;
    }
    if (errno != EEXIST) throw Error({target_.string(), 0}, "cannot write: " + systemError(errno));
  }
  throw Error({target_.string(), 0}, "cannot make a temporary file beside it");
}

void OutputFile::writeThrough(const std::string& content) {
  {
    const int own = isStandardOutput() ? 1 : descriptor_.value_or(-1);
    int fd = own;
    if (own >= 0) {
      std::cout.flush();
      std::cerr.flush();
      std::fflush(nullptr);
    } else {
      fd = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd < 0) throw Error({target_.string(), 0}, "cannot write: " + systemError(errno));
    }
    const bool ok = writeAll(fd, content.data(), content.size());
    const int saved = errno;
    if (fd != own) ::close(fd);
    if (!ok) throw Error({target_.string(), 0}, "cannot write: " + systemError(saved));
    committed_ = true;
  }
}

void OutputFile::write(const std::string& content) {
  if (stream_) return writeThrough(content);
  const fs::path& temporary = temporaryPath();
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) throw Error({target_.string(), 0}, "cannot write: " + systemError(errno));
  if (!writeAll(fd, content.data(), content.size()) || ::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    throw Error({target_.string(), 0}, "cannot write: " + systemError(saved));
  }
  if (::close(fd) != 0) throw Error({target_.string(), 0}, "cannot write: " + systemError(errno));
  killPointForTests();  // the new content beside the file, not yet in its place
  commit();
  killPointForTests();
}

void OutputFile::commit() {
  if (committed_) return;
  if (temporary_.empty()) throw Error({target_.string(), 0}, "nothing was written");
  if (stream_) {
    writeThrough(readTextFile(temporary_));
    ::unlink(temporary_.c_str());
    temporary_.clear();
    return;
  }
  struct stat old {};
  if (::stat(resolved_.c_str(), &old) == 0) ::chmod(temporary_.c_str(), old.st_mode & 07777);
  if (::rename(temporary_.c_str(), resolved_.c_str()) != 0)
    throw Error({target_.string(), 0}, "cannot replace: " + systemError(errno));
  temporary_.clear();
  committed_ = true;
}

OutputFolder::OutputFolder(fs::path target, std::string marker, bool (*ours)(const std::string&))
    : marker_(std::move(marker)), ours_(ours) {
  // "frames/" and "frames" name the same folder.
  target = target.lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  target_ = target;
  const std::string name = target_.string();
  if (name.empty() || name == "." || name == ".." || target_.filename() == "..")
    throw Error({name.empty() ? "." : name, 0}, "refusing to replace this folder; name a new folder for the output");
  std::error_code ec;
  const auto status = fs::symlink_status(target_, ec);
  if (fs::is_symlink(status)) throw Error({name, 0}, "is a link; name a new folder for the output");
  if (fs::exists(status) && !fs::is_directory(status)) throw Error({name, 0}, "exists and is not a folder");
  const fs::path parent = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  if (!fs::is_directory(parent, ec))
    throw Error({name, 0}, "cannot write: the folder " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK) != 0)
    throw Error({name, 0}, "cannot write in the folder " + parent.string() + ": " + systemError(errno));
  checkReplaceable();
}

void OutputFolder::checkReplaceable() const {
  std::error_code ec;
  if (!fs::is_directory(target_, ec)) return;
  bool marked = false, foreign = false;
  for (const auto& entry : fs::directory_iterator(target_)) {
    const std::string file = entry.path().filename().string();
    if (file == marker_)
      marked = true;
    else if (!entry.is_regular_file() || !ours_(file))
      foreign = true;
  }
  const bool empty = fs::is_empty(target_, ec);
  if (!empty && (!marked || foreign))
    throw Error({target_.string(), 0},
                "exists and holds files hormodular did not write; refusing to replace it "
                "(name a new folder, or empty this one)");
}

const fs::path& OutputFolder::temporaryPath() {
  if (!temporary_.empty()) return temporary_;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate = temporaryBeside(target_, "part");
    if (::mkdir(candidate.c_str(), 0755) == 0) {
      temporary_ = candidate;
      writeFileAtomically(temporary_ / marker_, "written by hormodular; replaced by its next output here\n");
      return temporary_;
    }
    if (errno != EEXIST) throw Error({target_.string(), 0}, "cannot make a folder beside it: " + systemError(errno));
  }
  throw Error({target_.string(), 0}, "cannot make a temporary folder beside it");
}

void OutputFolder::commit() {
  if (temporary_.empty()) throw Error({target_.string(), 0}, "nothing was written");
  checkReplaceable();
  std::error_code ec;
  if (fs::is_directory(target_, ec)) {
    for (const auto& entry : fs::directory_iterator(target_)) fs::remove(entry.path());
    if (::rmdir(target_.c_str()) != 0) throw Error({target_.string(), 0}, "cannot replace: " + systemError(errno));
  }
  if (::rename(temporary_.c_str(), target_.c_str()) != 0)
    throw Error({target_.string(), 0}, "cannot replace: " + systemError(errno));
  temporary_.clear();
}

OutputFolder::~OutputFolder() {
  if (temporary_.empty()) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);  // our own folder: only we and the program we ran wrote into it
}

TemporaryFolder::TemporaryFolder(const std::string& prefix) {
  std::string pattern = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data()))
    throw Error("cannot make a temporary folder " + pattern + ": " + std::strerror(errno));
  path_ = pattern;
}

TemporaryFolder::~TemporaryFolder() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);  // the folder this object made, and only it
}

void writeFileAtomically(const fs::path& file, const std::string& content) {
  OutputFile(file).write(content);
}

void refuseOutputOverInput(const fs::path& output, const std::vector<fs::path>& inputs) {
  if (output == "-") return;
  for (const auto& input : inputs) {
    if (input.empty()) continue;
    std::error_code ec;
    if (fs::equivalent(output, input, ec) && !ec)
      throw Error({output.string(), 0}, "is also an input of this command (" + input.string() +
                                            "); refusing to overwrite it: give another output");
  }
}

FolderLock::FolderLock(const fs::path& folder) : file_(folder / kFileName) {
  for (int attempt = 0;; ++attempt) {
    bool created = true;
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno == EEXIST) {
      created = false;
      fd_ = ::open(file_.c_str(), O_RDWR | O_CLOEXEC);
    }
    if (fd_ < 0) {
      if (errno == ENOENT && attempt < 100) continue;  // removed between the two opens
      throw Error({folder.string(), 0}, "cannot lock the folder: " + systemError(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int saved = errno;
      char pid[32] = {0};
      const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
      ::close(fd_);
      fd_ = -1;
      if (saved != EWOULDBLOCK) throw Error({folder.string(), 0}, "cannot lock the folder: " + systemError(saved));
      std::string holder = n > 0 ? std::string(pid, static_cast<size_t>(n)) : "";
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      throw Error({folder.string(), 0}, "in use by another hormodular process (PID " +
                                            (holder.empty() ? "unknown" : holder) +
                                            "); wait for it to finish or stop it");
    }
    // The holder of a lock may remove its file (a refused run, removeIfCreated): a lock on a file that
    // is no longer the one in the folder locks nothing, so take the one there now.
    struct stat held {
    }, there{};
    if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &there) == 0 && held.st_dev == there.st_dev &&
        held.st_ino == there.st_ino) {
      created_ = created;
      break;
    }
    ::close(fd_);
    fd_ = -1;
    if (attempt >= 100) throw Error({folder.string(), 0}, "cannot lock the folder: its lock file keeps changing");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the PID; only the message of a second process gets poorer.
  }
}

void FolderLock::removeIfCreated() {
  if (fd_ < 0) return;
  if (created_) ::unlink(file_.c_str());  // while still held: no other process holds it meanwhile
  ::close(fd_);
  fd_ = -1;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace hormodular
