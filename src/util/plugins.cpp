// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/plugins.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <sstream>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {

std::mutex& pluginMutex() {
  static std::mutex mutex;
  return mutex;
}

std::vector<std::filesystem::path>& loaded() {
  static std::vector<std::filesystem::path> plugins;
  return plugins;
}

// A plugin's undefined symbols (registerGaitModel, …) resolve against what is loaded globally.
// The program is; a Python extension module is loaded locally, so it is made global first.
void makeThisLibraryGlobal() {
  Dl_info self{};
  if (::dladdr(reinterpret_cast<void*>(&makeThisLibraryGlobal), &self) != 0 && self.dli_fname != nullptr)
    ::dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
}

}  // namespace

void loadPlugin(const std::filesystem::path& path) {
  const std::string where = "plugin " + path.string();
  std::error_code ec;
  if (path.empty()) throw Error("a plugin's path is empty");
  if (!std::filesystem::exists(path, ec)) throw Error(where + ": does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(where + ": is not a file");
  const auto canonical = std::filesystem::canonical(path, ec);
  const std::lock_guard lock(pluginMutex());
  for (const auto& p : loaded())
    if (p == canonical) return;
  makeThisLibraryGlobal();
  ::dlerror();
  void* handle = ::dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw Error(where + ": cannot be loaded (" + std::string(why ? why : "unknown reason") +
                "); a plugin is a shared library built for this hormodular (docs/architecture.md)");
  }
  using Register = void (*)();
  auto* registration = reinterpret_cast<Register>(::dlsym(handle, "hormodular_plugin_register"));
  if (registration == nullptr) {
    ::dlclose(handle);
    throw Error(where + ": defines no HORMODULAR_PLUGIN() (hormodular/plugins.hpp)");
  }
  try {
    registration();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  } catch (const std::exception& e) {
    throw Error(where + ": its registration failed: " + e.what());
  }
  loaded().push_back(canonical);  // never unloaded: what it registered stays in use
}

std::vector<std::filesystem::path> loadedPlugins() {
  const std::lock_guard lock(pluginMutex());
  return loaded();
}

void loadPluginsFromEnvironment() {
  const char* list = std::getenv("HORMODULAR_PLUGINS");
  if (list == nullptr) return;
  std::istringstream in(list);
  for (std::string path; std::getline(in, path, ':');)
    if (!path.empty()) {
      try {
        loadPlugin(path);
      } catch (const Error& e) {
        throw Error(std::string("HORMODULAR_PLUGINS: ") + e.what());
      }
    }
}

}  // namespace hormodular
