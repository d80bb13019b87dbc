#include "metrolux/geometry/mesh.h"

#include "metrolux/util/capacity_bytes.h"

namespace metrolux {

void TriangleMesh::append(const TriangleMesh& other, uint32_t material_offset) {
  // A part without normals gets zero ones ("unknown": world/world.h fills them in smoothly).
  const bool with_normals = has_normals() || other.has_normals();
  if (with_normals) normals.resize(positions.size(), Vec3{});
  auto base = static_cast<uint32_t>(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  if (with_normals) {
    if (other.has_normals())
      normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    else
      normals.resize(positions.size(), Vec3{});
  }
  if (has_uvs() || other.has_uvs()) {
    uvs.resize(base, Vec2{});
    if (other.has_uvs())
      uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
    else
      uvs.resize(positions.size(), Vec2{});
  }
  for (auto t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  for (auto m : other.material_ids) material_ids.push_back(m + material_offset);
}

size_t TriangleMesh::memory_bytes() const {
  return capacity_bytes(positions) + capacity_bytes(normals) + capacity_bytes(uvs) + capacity_bytes(triangles) +
         capacity_bytes(material_ids);
}

Bounds bounds_of(const TriangleMesh& mesh) {
  Bounds b;
  for (const auto& t : mesh.triangles)
    for (auto i : t) b.extend(mesh.positions[i]);
  return b;
}

double total_area(const TriangleMesh& mesh) {
  double sum = 0;
  for (size_t i = 0; i < mesh.triangle_count(); ++i) sum += mesh.area(i);
  return sum;
}

}  // namespace metrolux
