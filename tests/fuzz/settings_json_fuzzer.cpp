// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: simulation settings files (JSON), read through a memory file exactly as
// `--settings FILE` reads them. Any input loads valid settings or raises a hormodular::Error that
// names the file in our words, never a library's exception text alone.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/sim/settings.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const int fd = ::memfd_create("settings.json", 0);
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  if (fd < 0 || ::ftruncate(fd, 0) != 0 || ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) std::abort();
  try {
    hormodular::readSettingsFile(path).validate();
  } catch (const hormodular::Error& e) {
    // Our words first: the message never opens with the library's "[json.exception.…]".
    const std::string& m = e.message();
    if (e.where().file != path || m.starts_with("[json") || m.starts_with("not valid JSON: [json")) std::abort();
  }
  return 0;
}
