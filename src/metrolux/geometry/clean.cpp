// Mesh clean-up (tessellate.h).
//
// Coincident duplicates (drop_duplicate_triangles): a triangle with the same three positions
// (bit-exact, in any order) and the same material as an earlier one. Both would be hit at the
// same ray distance and the caster picks one arbitrarily, so each copy would receive about half
// the light and show half the radiance (McGuire's CornellBox-Original carries such a copy of one
// face of each box, the decimated bunnies dozens). A duplicate with another material is kept:
// it may be the other side of a two-coloured panel.
#include "metrolux/geometry/position_key.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <algorithm>
#include <unordered_set>

namespace metrolux {
namespace {

struct TriangleKey {
  PositionKey p[3];
  uint32_t material;
  bool operator==(const TriangleKey&) const = default;
};
struct TriangleKeyHash {
  size_t operator()(const TriangleKey& k) const {
    PositionKeyHash h;
    size_t x = k.material * 0x9E3779B97F4A7C15ull;
    for (const PositionKey& p : k.p) x = (x ^ h(p)) * 0xBF58476D1CE4E5B9ull;
    return x;
  }
};
bool key_less(const PositionKey& a, const PositionKey& b) {
  return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
}

}  // namespace

CleanStats clean_mesh(TriangleMesh& mesh, const std::string& where) {
  CleanStats stats;
  if (mesh.triangles.empty()) fail("{}: the mesh has no triangles", where);
  if (mesh.material_ids.size() != mesh.triangles.size()) mesh.material_ids.resize(mesh.triangles.size(), 0);
  const size_t nv = mesh.positions.size();
  // Relative area threshold: a triangle whose doubled area is below this fraction of the
  // squared longest edge is numerically a sliver/point.
  constexpr float kRelEps = 1e-12f;
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint32_t> mats;
  tris.reserve(mesh.triangles.size());
  mats.reserve(mesh.triangles.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv || !is_finite(mesh.positions[t[0]]) ||
        !is_finite(mesh.positions[t[1]]) || !is_finite(mesh.positions[t[2]])) {
      ++stats.dropped_nonfinite;
      continue;
    }
    Vec3 e0 = mesh.positions[t[1]] - mesh.positions[t[0]];
    Vec3 e1 = mesh.positions[t[2]] - mesh.positions[t[0]];
    Vec3 e2 = mesh.positions[t[2]] - mesh.positions[t[1]];
    float longest2 = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
    float area2 = length(cross(e0, e1));
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 0) || !std::isfinite(area2) ||
        area2 <= kRelEps * longest2) {
      ++stats.dropped_degenerate;
      continue;
    }
    tris.push_back(t);
    mats.push_back(mesh.material_ids[i]);
  }
  if (tris.empty())
    fail("{}: no valid triangle ({} with NaN/inf/out-of-range vertices, {} degenerate)", where, stats.dropped_nonfinite,
         stats.dropped_degenerate);
  if (stats.dropped() > 0)
    log::warn("{}: dropped {} triangles ({} with NaN/inf/out-of-range vertices, {} degenerate/zero-area)", where,
              stats.dropped(), stats.dropped_nonfinite, stats.dropped_degenerate);

  // Compact vertices to those still referenced.
  std::vector<uint32_t> remap(nv, UINT32_MAX);
  std::vector<Vec3> positions, normals;
  std::vector<Vec2> uvs;
  bool with_normals = mesh.normals.size() == nv;
  const bool with_uvs = mesh.uvs.size() == nv;
  for (auto& t : tris)
    for (auto& v : t) {
      if (remap[v] == UINT32_MAX) {
        remap[v] = static_cast<uint32_t>(positions.size());
        positions.push_back(mesh.positions[v]);
        if (with_uvs) {
          const Vec2 uv = mesh.uvs[v];
          uvs.push_back(std::isfinite(uv.x) && std::isfinite(uv.y) ? uv : Vec2{});
        }
        if (with_normals) {
          Vec3 n = mesh.normals[v];
          float len = length(n);
          normals.push_back(std::isfinite(len) && len > 0 ? n / len : Vec3{0, 0, 0});
        }
      }
      v = remap[v];
    }
  mesh.positions = std::move(positions);
  mesh.normals = with_normals ? std::move(normals) : std::vector<Vec3>{};
  mesh.uvs = with_uvs ? std::move(uvs) : std::vector<Vec2>{};
  mesh.triangles = std::move(tris);
  mesh.material_ids = std::move(mats);
  return stats;
}

size_t drop_duplicate_triangles(TriangleMesh& mesh) {
  if (mesh.material_ids.size() != mesh.triangles.size()) return 0;
  std::unordered_set<TriangleKey, TriangleKeyHash> seen;
  seen.reserve(mesh.triangles.size());
  size_t kept = 0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    TriangleKey key{
        {position_key(mesh.positions[t[0]]), position_key(mesh.positions[t[1]]), position_key(mesh.positions[t[2]])},
        mesh.material_ids[i]};
    std::sort(std::begin(key.p), std::end(key.p), key_less);
    if (!seen.insert(key).second) continue;
    mesh.triangles[kept] = t;
    mesh.material_ids[kept] = mesh.material_ids[i];
    ++kept;
  }
  const size_t dropped = mesh.triangles.size() - kept;
  mesh.triangles.resize(kept);
  mesh.material_ids.resize(kept);
  return dropped;
}

}  // namespace metrolux
