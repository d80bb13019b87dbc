#pragma once
// Small hand-built scenes for the render-layer tests (independent of the built-in scenes).
#include "metrolux/math/vec.h"
#include "metrolux/scene/scene.h"
#include "metrolux/world/world.h"

#include <cmath>
#include <optional>
#include <utility>

namespace metrolux::test {

// Appends the quad p0 p1 p2 p3 (two triangles, front = (p1-p0)x(p2-p0) side) with material mat.
inline void add_quad(TriangleMesh& mesh, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t mat) {
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  for (Vec3 p : {p0, p1, p2, p3}) mesh.positions.push_back(p);
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
  mesh.material_ids.push_back(mat);
  mesh.material_ids.push_back(mat);
}

inline Material diffuse(Rgb kd, Rgb Le = Rgb{0.0f}) {
  Material m;
  m.kd = kd;
  m.Le = Le;
  return m;
}

// Barycentrics (b1, b2) of p in patch `patch` if p lies on it (within tol of its plane).
inline std::optional<std::pair<float, float>> barycentrics_on(const World& world, size_t patch, Vec3 p,
                                                              float tol = 1e-4f) {
  const PatchGeometry& g = world.patch(patch);
  const Vec3 d = p - g.p0;
  if (std::abs(dot(d, g.normal)) > tol) return std::nullopt;
  const float d11 = dot(g.e1, g.e1), d12 = dot(g.e1, g.e2), d22 = dot(g.e2, g.e2);
  const float r1 = dot(d, g.e1), r2 = dot(d, g.e2);
  const float det = d11 * d22 - d12 * d12;
  const float b1 = (r1 * d22 - r2 * d12) / det, b2 = (r2 * d11 - r1 * d12) / det;
  if (b1 < -1e-6f || b2 < -1e-6f || b1 + b2 > 1 + 1e-6f) return std::nullopt;
  return std::make_pair(b1, b2);
}

// The patch (and barycentrics) containing p; patch_count() if none.
struct PatchAt {
  size_t patch;
  float b1, b2;
};
inline PatchAt find_patch(const World& world, Vec3 p) {
  for (size_t i = 0; i < world.patch_count(); ++i)
    if (auto b = barycentrics_on(world, i, p)) return {i, b->first, b->second};
  return {world.patch_count(), 0, 0};
}

// Floor z = 0 over [-4,4]^2 (front +z) and a square light of side `light_side` centred above the
// origin at height `height`, emitting downward (front -z). Materials: 0 floor, 1 light.
inline Scene floor_under_square_light(const Material& floor, Rgb Le, float light_side, float height) {
  Scene s;
  s.name = "floor_under_square_light";
  s.materials = {floor, diffuse(Rgb{0.0f}, Le)};
  // Floor corners chosen so that the origin is not on the diagonal of the quad.
  add_quad(s.mesh, {-4, -4.5f, 0}, {4.5f, -4, 0}, {4, 4, 0}, {-4, 4, 0}, 0);
  const float a = 0.5f * light_side;
  add_quad(s.mesh, {-a, -a, height}, {-a, a, height}, {a, a, height}, {a, -a, height}, 1);
  return s;
}

// Irradiance form factor from a point to a parallel a x b rectangle whose corner lies at height h
// straight above it (Howell's catalogue C-11): F = 1/(2 pi) [A/sqrt(1+A^2) atan(B/sqrt(1+A^2)) +
// B/sqrt(1+B^2) atan(A/sqrt(1+B^2))], A = a/h, B = b/h.
inline double point_to_corner_rectangle_form_factor(double a, double b, double h) {
  const double A = a / h, B = b / h;
  const double sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * M_PI);
}

// Closed unit box [0,1]^3 seen from inside (all fronts inward), each face a grid x grid of quads;
// the centre quad of the ceiling (grid odd) emits Le downward. Floor/ceiling/back grey, left red,
// right green, front (z = 1) light grey. Materials: 0 grey, 1 red, 2 green, 3 light grey, 4 light.
inline Scene closed_box_with_light(int grid, Rgb Le, float grey = 0.6f) {
  Scene s;
  s.name = "closed_box";
  s.materials = {diffuse(Rgb{grey}), diffuse({0.6f, 0.1f, 0.1f}), diffuse({0.1f, 0.6f, 0.1f}), diffuse(Rgb{0.8f}),
                 diffuse(Rgb{0.5f}, Le)};
  // A face: origin o, edge vectors u, v with u x v pointing inward.
  auto face = [&](Vec3 o, Vec3 u, Vec3 v, uint32_t mat, bool light_in_centre) {
    for (int i = 0; i < grid; ++i)
      for (int j = 0; j < grid; ++j) {
        const float g = static_cast<float>(grid);
        Vec3 p0 = o + u * (i / g) + v * (j / g);
        Vec3 p1 = p0 + u * (1 / g), p3 = p0 + v * (1 / g), p2 = p1 + v * (1 / g);
        const bool centre = light_in_centre && i == grid / 2 && j == grid / 2;
        add_quad(s.mesh, p0, p1, p2, p3, centre ? 4u : mat);
      }
  };
  face({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0, false);  // floor y=0, normal +y
  face({0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0, true);   // ceiling y=1, normal -y
  face({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0, false);  // back z=0, normal +z
  face({0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 3, false);  // front z=1, normal -z
  face({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1, false);  // left x=0, normal +x
  face({1, 0, 0}, {0, 0, 1}, {0, 1, 0}, 2, false);  // right x=1, normal -x
  return s;
}

}  // namespace metrolux::test
