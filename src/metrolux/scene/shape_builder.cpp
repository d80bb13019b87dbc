#include "metrolux/scene/shape_builder.h"

#include <cmath>

namespace metrolux::shapes {

uint32_t MeshBuilder::vertex(Vec3 p, Vec3 n) {
  auto id = static_cast<uint32_t>(mesh_.positions.size());
  mesh_.positions.push_back(p);
  if (with_normals_) mesh_.normals.push_back(n);
  return id;
}

void MeshBuilder::triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t material) {
  mesh_.triangles.push_back({a, b, c});
  mesh_.material_ids.push_back(material);
}

namespace {
// Appends (a, b, c) or (a, c, b), whichever has its winding normal along `facing`.
void oriented(MeshBuilder& b, uint32_t v0, uint32_t v1, uint32_t v2, uint32_t material, Vec3 facing) {
  const auto& pos = b.mesh().positions;
  Vec3 n = cross(pos[v1] - pos[v0], pos[v2] - pos[v0]);
  if (dot(n, facing) >= 0)
    b.triangle(v0, v1, v2, material);
  else
    b.triangle(v0, v2, v1, material);
}
}  // namespace

void MeshBuilder::quad(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t material, Vec3 facing) {
  Vec3 n = cross(p1 - p0, p2 - p0) + cross(p2 - p0, p3 - p0);
  if (dot(n, facing) < 0) std::swap(p1, p3);
  n = normalize(cross(p1 - p0, p2 - p0) + cross(p2 - p0, p3 - p0));
  uint32_t a = vertex(p0, n), b = vertex(p1, n), c = vertex(p2, n), d = vertex(p3, n);
  triangle(a, b, c, material);
  triangle(a, c, d, material);
}

void MeshBuilder::voxel_boundary(const std::vector<float>& xs, const std::vector<float>& ys,
                                 const std::vector<float>& zs, const std::function<bool(int, int, int)>& inside,
                                 int sub, bool inward, const std::function<uint32_t(Vec3, Vec3)>& material) {
  const std::vector<float>* lat[3] = {&xs, &ys, &zs};
  const int n[3] = {static_cast<int>(xs.size()) - 1, static_cast<int>(ys.size()) - 1, static_cast<int>(zs.size()) - 1};
  // Coordinate of fine lattice index g on an axis: one formula for every face that uses it.
  auto coord = [&](int axis, int g) {
    const auto& l = *lat[axis];
    int cell = g / sub, r = g % sub;
    if (r == 0) return l[static_cast<size_t>(cell)];
    float lo = l[static_cast<size_t>(cell)], hi = l[static_cast<size_t>(cell) + 1];
    return lo + (hi - lo) * (static_cast<float>(r) / static_cast<float>(sub));
  };
  auto solid = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2] && inside(i, j, k);
  };
  std::map<std::tuple<int, int, int, int>, uint32_t> shared;
  auto lattice_vertex = [&](int g[3], int dir, Vec3 normal) {
    auto key = std::tuple{g[0], g[1], g[2], with_normals_ ? dir : 0};
    auto it = shared.find(key);
    if (it != shared.end()) return it->second;
    uint32_t v = vertex({coord(0, g[0]), coord(1, g[1]), coord(2, g[2])}, normal);
    shared.emplace(key, v);
    return v;
  };
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        if (!solid(i, j, k)) continue;
        const int cell[3] = {i, j, k};
        for (int axis = 0; axis < 3; ++axis)
          for (int side : {-1, 1}) {
            int nb[3] = {i, j, k};
            nb[axis] += side;
            if (solid(nb[0], nb[1], nb[2])) continue;
            Vec3 normal{};
            normal[axis] = static_cast<float>(inward ? -side : side);
            int dir = axis * 2 + (normal[axis] > 0 ? 1 : 0);
            int b = (axis + 1) % 3, c = (axis + 2) % 3;
            int plane = (cell[axis] + (side > 0 ? 1 : 0)) * sub;
            for (int u = 0; u < sub; ++u)
              for (int w = 0; w < sub; ++w) {
                uint32_t v[4];
                const int du[4] = {0, 1, 1, 0}, dw[4] = {0, 0, 1, 1};
                for (int q = 0; q < 4; ++q) {
                  int g[3];
                  g[axis] = plane;
                  g[b] = cell[b] * sub + u + du[q];
                  g[c] = cell[c] * sub + w + dw[q];
                  v[q] = lattice_vertex(g, dir, normal);
                }
                const auto& pos = mesh_.positions;
                Vec3 center = (pos[v[0]] + pos[v[2]]) * 0.5f;
                uint32_t m = material(center, normal);
                if (m == kSkipFace) continue;
                oriented(*this, v[0], v[1], v[2], m, normal);
                oriented(*this, v[0], v[2], v[3], m, normal);
              }
          }
      }
}

void MeshBuilder::cylinder(float cx, float cz, float radius, float y0, float y1, int sides, int rings,
                           uint32_t material) {
  auto base = static_cast<uint32_t>(mesh_.positions.size());
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < sides; ++s) {
      float theta = 2 * kPi * static_cast<float>(s) / static_cast<float>(sides);
      float y = r == rings ? y1 : y0 + (y1 - y0) * static_cast<float>(r) / static_cast<float>(rings);
      Vec3 n{std::cos(theta), 0, std::sin(theta)};
      vertex({cx + radius * n.x, y, cz + radius * n.z}, n);
    }
  auto id = [&](int r, int s) { return base + static_cast<uint32_t>(r * sides + (s % sides)); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < sides; ++s) {
      float theta = 2 * kPi * (static_cast<float>(s) + 0.5f) / static_cast<float>(sides);
      Vec3 out{std::cos(theta), 0, std::sin(theta)};
      oriented(*this, id(r, s), id(r, s + 1), id(r + 1, s + 1), material, out);
      oriented(*this, id(r, s), id(r + 1, s + 1), id(r + 1, s), material, out);
    }
}

float MeshBuilder::torus_knot(Vec3 center, float scale, float tube, int p, int q, int along, int around,
                              uint32_t material) {
  struct D3 {
    double x, y, z;
  };
  auto curve = [&](double t) {
    double r = 2 + std::cos(q * t);
    return D3{scale * r * std::cos(p * t), scale * r * std::sin(p * t), -scale * std::sin(q * t)};
  };
  auto sub = [](D3 a, D3 b) { return D3{a.x - b.x, a.y - b.y, a.z - b.z}; };
  auto crs = [](D3 a, D3 b) { return D3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; };
  auto unit = [](D3 a) {
    double l = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    return D3{a.x / l, a.y / l, a.z / l};
  };
  auto base = static_cast<uint32_t>(mesh_.positions.size());
  float lowest = INFINITY;
  const double h = 1e-4;
  for (int i = 0; i < along; ++i) {
    double t = 2 * std::numbers::pi * i / along;
    D3 c = curve(t), cp = curve(t + h), cm = curve(t - h);
    D3 tangent = unit(sub(cp, cm));
    D3 accel{cp.x - 2 * c.x + cm.x, cp.y - 2 * c.y + cm.y, cp.z - 2 * c.z + cm.z};
    D3 binormal = unit(crs(tangent, accel));  // Frenet frame: periodic in t, so the tube closes
    D3 normal = crs(binormal, tangent);
    for (int j = 0; j < around; ++j) {
      double phi = 2 * std::numbers::pi * j / around;
      double cs = std::cos(phi), sn = std::sin(phi);
      Vec3 n{static_cast<float>(cs * normal.x + sn * binormal.x), static_cast<float>(cs * normal.y + sn * binormal.y),
             static_cast<float>(cs * normal.z + sn * binormal.z)};
      n = normalize(n);
      Vec3 pos = center + Vec3{static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)} + n * tube;
      lowest = std::min(lowest, pos.y);
      vertex(pos, n);
    }
  }
  auto id = [&](int i, int j) { return base + static_cast<uint32_t>((i % along) * around + (j % around)); };
  const auto& pos = mesh_.positions;
  for (int i = 0; i < along; ++i)
    for (int j = 0; j < around; ++j) {
      // Outward: from the curve point (the mean of the ring) towards the quad.
      Vec3 ring_center{};
      for (int k = 0; k < around; ++k) ring_center += pos[id(i, k)];
      ring_center = ring_center / static_cast<float>(around);
      Vec3 out = (pos[id(i, j)] + pos[id(i, j + 1)]) * 0.5f - ring_center;
      oriented(*this, id(i, j), id(i + 1, j), id(i + 1, j + 1), material, out);
      oriented(*this, id(i, j), id(i + 1, j + 1), id(i, j + 1), material, out);
    }
  return lowest;
}

void MeshBuilder::icosphere(Vec3 center, float radius, int levels, bool inward,
                            const std::function<uint32_t(Vec3)>& material) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = normalize(p);
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      auto id = static_cast<uint32_t>(v.size());
      v.push_back(normalize(v[a] + v[b]));
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(f.size() * 4);
    for (auto [a, b, c] : f) {
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  auto base = static_cast<uint32_t>(mesh_.positions.size());
  for (Vec3 p : v) vertex(center + p * radius, inward ? -p : p);
  for (auto [a, b, c] : f) {
    Vec3 centroid = (v[a] + v[b] + v[c]) / 3.0f;
    oriented(*this, base + a, base + b, base + c, material(center + centroid * radius), inward ? -centroid : centroid);
  }
}

}  // namespace metrolux::shapes
