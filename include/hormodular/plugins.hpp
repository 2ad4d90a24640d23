// SPDX-License-Identifier: GPL-3.0-or-later
// Plugins: a shared library, built against these headers with the same compiler, that registers
// gait models, terrain kinds, fitness measures, evolution algorithms or protocols of its own, so
// that `hormodular --plugin FILE.so …` and Python's hormodular.load_plugin(FILE) run them without
// a rebuilt hormodular (docs/architecture.md "Registries"). A plugin is one file:
//
//   #include "hormodular/plugins.hpp"
//   class MyModel final : public hormodular::GaitModel { … };
//   HORMODULAR_PLUGIN() { hormodular::registerGaitModel(std::make_shared<MyModel>()); }
//
// Build it with `add_library(my_plugin MODULE my_plugin.cpp)` linked to hormodular::hormodular's
// headers only (its symbols come from the program that loads it).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

// The one function a plugin exports: it registers what the plugin defines (throw Error to refuse).
#define HORMODULAR_PLUGIN()                                                            \
  extern "C" __attribute__((visibility("default"))) void hormodular_plugin_register(); \
  extern "C" void hormodular_plugin_register()

namespace hormodular {

// Loads the plugin at `path` and runs its registration, once per file (loading it again does
// nothing). Throws Error naming the file: not found, not a shared library of this machine, no
// HORMODULAR_PLUGIN(), or a registration refused (a name registered already, …).
void loadPlugin(const std::filesystem::path& path);
// The plugins loaded so far, in order (canonical paths).
std::vector<std::filesystem::path> loadedPlugins();
// The plugins named by the environment variable HORMODULAR_PLUGINS (paths separated by ':').
void loadPluginsFromEnvironment();

}  // namespace hormodular
