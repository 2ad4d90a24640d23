// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/cad/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::cad {

namespace {

Vec3 minus(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Möller–Trumbore: does the ray origin + t·direction (t > 0) cross the triangle?
bool rayHits(const Vec3& origin, const Vec3& direction, const std::array<Vec3, 3>& triangle) {
  const Vec3 edge1 = minus(triangle[1], triangle[0]);
  const Vec3 edge2 = minus(triangle[2], triangle[0]);
  const Vec3 p = cross(direction, edge2);
  const double determinant = dot(edge1, p);
  if (std::abs(determinant) < 1e-14) return false;
  const double inverse = 1.0 / determinant;
  const Vec3 s = minus(origin, triangle[0]);
  const double u = dot(s, p) * inverse;
  if (u < 0 || u > 1) return false;
  const Vec3 q = cross(s, edge1);
  const double v = dot(direction, q) * inverse;
  if (v < 0 || u + v > 1) return false;
  return dot(edge2, q) * inverse > 1e-12;
}

Mesh readBinary(const std::string& bytes, const std::filesystem::path& file) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() != 84 + std::size_t{count} * 50)
    throw Error({file.string(), 0}, "binary STL: size does not match its " + std::to_string(count) + " triangles");
  Mesh mesh;
  mesh.triangles.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const char* record = bytes.data() + 84 + std::size_t{i} * 50 + 12;
    for (int corner = 0; corner < 3; ++corner)
      for (int axis = 0; axis < 3; ++axis) {
        float value = 0;
        std::memcpy(&value, record + (corner * 3 + axis) * 4, 4);
        mesh.triangles[i][corner][axis] = value;
      }
  }
  return mesh;
}

Mesh readAscii(const std::string& text, const std::filesystem::path& file) {
  Mesh mesh;
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  std::array<Vec3, 3> triangle{};
  int corners = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "outer") {
      corners = 0;
    } else if (keyword == "vertex") {
      if (corners == 3) throw Error({file.string(), lineNumber}, "a facet with more than 3 vertices");
      std::string x, y, z;
      words >> x >> y >> z;
      const auto vx = parseNumber(x), vy = parseNumber(y), vz = parseNumber(z);
      if (!vx || !vy || !vz) throw Error({file.string(), lineNumber}, "a vertex needs three numbers");
      triangle[corners++] = {*vx, *vy, *vz};
    } else if (keyword == "endloop") {
      if (corners != 3) throw Error({file.string(), lineNumber}, "a facet without 3 vertices");
      mesh.triangles.push_back(triangle);
    }
  }
  return mesh;
}

}  // namespace

double Mesh::volume() const {
  double sixTimes = 0;
  for (const auto& t : triangles) sixTimes += dot(t[0], cross(t[1], t[2]));
  return sixTimes / 6.0;
}

BoundingBox Mesh::bounds() const {
  if (triangles.empty()) return {};
  BoundingBox box{
      {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()},
      {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
       std::numeric_limits<double>::lowest()}};
  for (const auto& t : triangles)
    for (const auto& v : t)
      for (int axis = 0; axis < 3; ++axis) {
        box.min[axis] = std::min(box.min[axis], v[axis]);
        box.max[axis] = std::max(box.max[axis], v[axis]);
      }
  return box;
}

std::size_t Mesh::badEdgeCount() const {
  std::map<Vec3, int> vertexIds;
  auto id = [&](const Vec3& v) { return vertexIds.emplace(v, static_cast<int>(vertexIds.size())).first->second; };
  // Directed edge -> how many times it is traversed.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : triangles) {
    const int a = id(t[0]), b = id(t[1]), c = id(t[2]);
    ++directed[{a, b}];
    ++directed[{b, c}];
    ++directed[{c, a}];
  }
  std::size_t bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  return bad;
}

bool Mesh::contains(const Vec3& point) const {
  static const Vec3 directions[3] = {{0.5773, 0.5814, 0.5731}, {-0.3127, 0.8123, -0.4923}, {0.7071, -0.1234, -0.6963}};
  int inside = 0;
  for (const auto& direction : directions) {
    int crossings = 0;
    for (const auto& t : triangles) crossings += rayHits(point, direction, t) ? 1 : 0;
    inside += crossings % 2;
  }
  return inside >= 2;
}

std::string binaryStl(const Mesh& mesh) {
  std::string bytes(80, ' ');
  bytes.replace(0, 22, "hormodular module mesh");
  auto put = [&bytes](const void* data, std::size_t size) { bytes.append(static_cast<const char*>(data), size); };
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  put(&count, 4);
  for (const auto& t : mesh.triangles) {
    Vec3 normal = cross(minus(t[1], t[0]), minus(t[2], t[0]));
    const double length = std::sqrt(dot(normal, normal));
    for (double& v : normal) v = length > 0 ? v / length : 0;
    for (double v : normal) {
      const auto f = static_cast<float>(v);
      put(&f, 4);
    }
    for (const auto& corner : t)
      for (double v : corner) {
        const auto f = static_cast<float>(v);
        put(&f, 4);
      }
    const std::uint16_t attributes = 0;
    put(&attributes, 2);
  }
  return bytes;
}

Mesh readStl(const std::filesystem::path& file) {
  const std::string bytes = readFileBytes(file);
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + std::size_t{count} * 50) return readBinary(bytes, file);
  }
  if (bytes.rfind("solid", 0) != 0) throw Error({file.string(), 1}, "not an STL file (neither ASCII nor binary)");
  return readAscii(bytes, file);
}

}  // namespace hormodular::cad
