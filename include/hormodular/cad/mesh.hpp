// SPDX-License-Identifier: GPL-3.0-or-later
// Triangle meshes read from STL: the measurements the CAD reports and the tests probe.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace hormodular::cad {

using Vec3 = std::array<double, 3>;

struct BoundingBox {
  Vec3 min{0, 0, 0}, max{0, 0, 0};
  Vec3 size() const { return {max[0] - min[0], max[1] - min[1], max[2] - min[2]}; }
};

struct Mesh {
  std::vector<std::array<Vec3, 3>> triangles;

  double volume() const;  // signed (divergence theorem): positive when the normals point out
  BoundingBox bounds() const;
  // Edges (after merging identical vertices) not shared by exactly one other triangle traversing
  // them the opposite way: 0 for a closed, consistently oriented (manifold) surface.
  std::size_t badEdgeCount() const;
  // Point-in-solid by ray parity, voted over three skewed directions.
  bool contains(const Vec3& point) const;
};

// ASCII or binary STL; throws Error naming the file and the problem.
Mesh readStl(const std::filesystem::path& file);
// The bytes of a binary STL file (what MuJoCo reads), normals from the winding.
std::string binaryStl(const Mesh& mesh);

}  // namespace hormodular::cad
