// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/mesh_options.hpp"

#include <unistd.h>

#include <filesystem>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/cad/module_meshes.hpp"
#include "hormodular/error.hpp"

namespace hormodular::cli {

namespace fs = std::filesystem;

namespace {

class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (fs::temp_directory_path() / "hormodular-meshes-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw Error("cannot make a temporary folder for the module meshes");
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

void MeshCli::addTo(CLI::App* app) {
  app->add_flag("--meshes", meshes,
                "Draw the modules as their printed parts (module-cad's STL, made with openscad) "
                "instead of boxes; "
                "the physics stays the boxes'");
  app->add_option("--mesh-folder", folder,
                  "With --meshes: read lower.stl and upper.stl from this folder (module-cad -o "
                  "DIR), or write them "
                  "there first; implies --meshes");
}

std::optional<ModuleMeshes> MeshCli::load(const SimulationSettings& settings) const {
  if (!meshes && folder.empty()) return std::nullopt;
  const cad::ModuleRecipe recipe = cad::moduleRecipe(settings.module.name);
  const cad::ModuleGeometry geometry =
      cad::deriveModule(cad::loadServo(recipe.servo), cad::loadBoard(recipe.board), recipe.horn);
  cad::HalfMeshes halves;
  if (folder.empty()) {
    const TemporaryFolder temporary;
    halves = cad::printedHalfMeshes(geometry, temporary.path());
  } else {
    if (fs::exists(folder) && !fs::is_directory(folder)) throw Error({folder, 0}, "--mesh-folder: not a folder");
    halves = cad::printedHalfMeshes(geometry, folder);
  }
  return ModuleMeshes{cad::binaryStl(halves.body), cad::binaryStl(halves.head)};
}

}  // namespace hormodular::cli
