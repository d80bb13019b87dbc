#include "metrolux/render/vertex_radiance.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/util/error.h"

#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace metrolux {
namespace {

uint32_t find(std::vector<uint32_t>& parent, uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

SmoothVertices build_smooth_vertices(const TriangleMesh& mesh, float crease_angle_deg) {
  const size_t nt = mesh.triangle_count();
  const size_t nv = mesh.vertex_count();
  // Weld bit-identical positions: canonical[v] = the first vertex with that position.
  std::vector<uint32_t> canonical(nv);
  {
    std::unordered_map<PositionKey, uint32_t, PositionKeyHash> first;
    first.reserve(nv);
    for (uint32_t v = 0; v < nv; ++v) canonical[v] = first.emplace(position_key(mesh.positions[v]), v).first->second;
  }
  // Incidence lists: triangles (and corner) at each canonical vertex (CSR layout).
  std::vector<uint32_t> offset(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) ++offset[canonical[v] + 1];
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  std::vector<uint32_t> incident(offset[nv]);  // value: 3 * triangle + corner
  {
    std::vector<uint32_t> fill(offset.begin(), offset.end() - 1);
    for (uint32_t t = 0; t < nt; ++t)
      for (uint32_t c = 0; c < 3; ++c) incident[fill[canonical[mesh.triangles[t][c]]]++] = 3 * t + c;
  }
  std::vector<Vec3> normal(nt);
  for (size_t t = 0; t < nt; ++t) {
    Vec3 n = mesh.cross_normal(t);
    float len = length(n);
    normal[t] = len > 0 && std::isfinite(len) ? n / len : Vec3{};
  }
  const float cos_crease = std::cos(crease_angle_deg * kPi / 180.0f);
  auto material = [&](uint32_t t) { return mesh.material_ids.empty() ? 0u : mesh.material_ids[t]; };

  SmoothVertices out;
  out.corners.assign(nt, {0, 0, 0});
  std::vector<uint32_t> parent, root_vertex;
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t begin = offset[v], end = offset[v + 1];
    if (begin == end) continue;
    const uint32_t n = end - begin;
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0u);
    // Join pairs that share an edge at v and are alike (O(n^2) in the valence, which is small).
    for (uint32_t a = 0; a < n; ++a) {
      const uint32_t ta = incident[begin + a] / 3, ca = incident[begin + a] % 3;
      for (uint32_t b = a + 1; b < n; ++b) {
        const uint32_t tb = incident[begin + b] / 3, cb = incident[begin + b] % 3;
        if (ta == tb || material(ta) != material(tb)) continue;
        if (dot(normal[ta], normal[tb]) < cos_crease) continue;
        // Share an edge at v: one of ta's other two corners is one of tb's other two corners.
        bool shared = false;
        for (uint32_t i = 1; i < 3 && !shared; ++i)
          for (uint32_t j = 1; j < 3 && !shared; ++j)
            shared = canonical[mesh.triangles[ta][(ca + i) % 3]] == canonical[mesh.triangles[tb][(cb + j) % 3]];
        if (!shared) continue;
        uint32_t ra = find(parent, a), rb = find(parent, b);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
    root_vertex.assign(n, UINT32_MAX);
    for (uint32_t a = 0; a < n; ++a) {
      uint32_t r = find(parent, a);
      if (root_vertex[r] == UINT32_MAX) {
        root_vertex[r] = static_cast<uint32_t>(out.position_index.size());
        out.position_index.push_back(v);
      }
      out.corners[incident[begin + a] / 3][incident[begin + a] % 3] = root_vertex[r];
    }
  }
  return out;
}

std::vector<Rgb> average_to_vertices(const TriangleMesh& mesh, const SmoothVertices& smooth,
                                     const std::vector<Rgb>& per_triangle) {
  return average_to_vertices(mesh, smooth, per_triangle, {});
}

std::vector<Rgb> average_to_vertices(const TriangleMesh& mesh, const SmoothVertices& smooth,
                                     const std::vector<Rgb>& per_triangle, const std::vector<float>& weights) {
  if (per_triangle.size() != mesh.triangle_count())
    fail("average_to_vertices: {} values for {} triangles", per_triangle.size(), mesh.triangle_count());
  if (!weights.empty() && weights.size() != mesh.triangle_count())
    fail("average_to_vertices: {} weights for {} triangles", weights.size(), mesh.triangle_count());
  const size_t n = smooth.vertex_count();
  std::vector<Rgbd> sum(n), plain(n);
  std::vector<double> weight(n, 0.0);
  std::vector<uint32_t> count(n, 0);
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const double area = weights.empty() ? mesh.area(t) : weights[t];
    Rgb value = per_triangle[t];
    Rgb weighted = value * static_cast<float>(area);
    for (uint32_t sv : smooth.corners[t]) {
      sum[sv] += weighted;
      weight[sv] += area;
      plain[sv] += value;
      ++count[sv];
    }
  }
  std::vector<Rgb> out(n);
  for (size_t i = 0; i < n; ++i) {
    if (weight[i] > 0) out[i] = sum[i].to_rgb(1.0 / weight[i]);
    else if (count[i] > 0) out[i] = plain[i].to_rgb(1.0 / count[i]);
  }
  return out;
}

VertexRadiance make_vertex_radiance(const TriangleMesh& mesh, const std::vector<Rgb>& front_values,
                                    const std::vector<Rgb>& back_values, float crease_angle_deg,
                                    const std::vector<float>& front_weights, const std::vector<float>& back_weights) {
  VertexRadiance out;
  out.smooth = build_smooth_vertices(mesh, crease_angle_deg);
  out.front = average_to_vertices(mesh, out.smooth, front_values, front_weights);
  out.back = average_to_vertices(mesh, out.smooth, back_values, back_weights);
  return out;
}

}  // namespace metrolux
