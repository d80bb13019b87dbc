#include "metrolux/render/vertex_radiance.h"

#include "metrolux/util/error.h"

#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace metrolux {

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
    if (weight[i] > 0)
      out[i] = sum[i].to_rgb(1.0 / weight[i]);
    else if (count[i] > 0)
      out[i] = plain[i].to_rgb(1.0 / count[i]);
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
