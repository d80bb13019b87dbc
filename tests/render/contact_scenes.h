#pragma once
// Scenes with objects resting on single-quad surfaces (world/open_area.h), for the contact
// tests and the contact benchmark, and the path-traced mean radiance over a side's open part.
#include "metrolux/math/sampling.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/render/surface_point.h"
#include "metrolux/scene/scene.h"
#include "metrolux/world/world.h"
#include "render_test_scenes.h"

#include <cmath>
#include <string>

namespace metrolux::test {

// Appends quad p0 p1 p2 p3 as two triangles whose front faces `facing`.
inline void contact_quad(TriangleMesh& mesh, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t mat, Vec3 facing) {
  if (dot(cross(p1 - p0, p2 - p0), facing) < 0) std::swap(p1, p3);
  add_quad(mesh, p0, p1, p2, p3, mat);
}

// Axis-aligned box [lo, hi], faces outward; faces listed in `skip` ("-y" for the bottom, "-z"
// for the back, ...) are left out.
inline void contact_box(TriangleMesh& mesh, Vec3 lo, Vec3 hi, uint32_t mat, const std::string& skip = "") {
  auto want = [&](const char* f) { return skip.find(f) == std::string::npos; };
  if (want("-y"))
    contact_quad(mesh, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}, mat, {0, -1, 0});
  if (want("+y"))
    contact_quad(mesh, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}, mat, {0, 1, 0});
  if (want("-x"))
    contact_quad(mesh, {lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {lo.x, lo.y, hi.z}, mat, {-1, 0, 0});
  if (want("+x"))
    contact_quad(mesh, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}, mat, {1, 0, 0});
  if (want("-z"))
    contact_quad(mesh, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z}, mat, {0, 0, -1});
  if (want("+z"))
    contact_quad(mesh, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}, mat, {0, 0, 1});
}

// A closed room [-1,1] x [0,2] x [-1,1] of single-quad faces (fronts inward), a 0.5 x 0.5 light
// 1e-3 below the ceiling; box A (no bottom face, like McGuire's boxes) resting on the floor,
// box B (closed) pushed against the back wall and resting on the floor, and a thin single-sided
// panel standing on the floor, lit on both sides. Materials: 0 room (grey 0.7), 1 light,
// 2 box A, 3 box B, 4 panel. Footprints: A on the floor x in [-0.7,-0.1], z in [0,0.6]; B on the
// floor x in [0.1,0.7], z in [-1,-0.5], and on the back wall x in [0.1,0.7], y in [0,0.7].
struct ContactRoom {
  static constexpr float kAFootprint = 0.6f * 0.6f, kBFloor = 0.6f * 0.5f, kBWall = 0.6f * 0.7f;
};
inline Scene contact_room() {
  Scene s;
  s.name = "contact_room";
  Material room, light, a, b, panel;
  room.kd = Rgb{0.7f};
  light.kd = Rgb{0.0f};
  light.Le = Rgb{12.0f};
  a.kd = Rgb{0.8f, 0.6f, 0.5f};
  b.kd = Rgb{0.5f, 0.7f, 0.8f};
  panel.kd = Rgb{0.75f};
  s.materials = {room, light, a, b, panel};
  TriangleMesh& m = s.mesh;
  contact_quad(m, {-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, 0, {0, 1, 0});    // floor
  contact_quad(m, {-1, 2, -1}, {1, 2, -1}, {1, 2, 1}, {-1, 2, 1}, 0, {0, -1, 0});   // ceiling
  contact_quad(m, {-1, 0, -1}, {1, 0, -1}, {1, 2, -1}, {-1, 2, -1}, 0, {0, 0, 1});  // back
  contact_quad(m, {-1, 0, 1}, {1, 0, 1}, {1, 2, 1}, {-1, 2, 1}, 0, {0, 0, -1});     // front
  contact_quad(m, {-1, 0, -1}, {-1, 2, -1}, {-1, 2, 1}, {-1, 0, 1}, 0, {1, 0, 0});  // left
  contact_quad(m, {1, 0, -1}, {1, 2, -1}, {1, 2, 1}, {1, 0, 1}, 0, {-1, 0, 0});     // right
  const float yl = 2.0f - 1e-3f;
  contact_quad(m, {-0.25f, yl, -0.25f}, {0.25f, yl, -0.25f}, {0.25f, yl, 0.25f}, {-0.25f, yl, 0.25f}, 1, {0, -1, 0});
  contact_box(m, {-0.7f, 0, 0}, {-0.1f, 0.6f, 0.6f}, 2, "-y");
  contact_box(m, {0.1f, 0, -1}, {0.7f, 0.7f, -0.5f}, 3);
  contact_quad(m, {0.5f, 0, 0.1f}, {0.5f, 0.8f, 0.1f}, {0.5f, 0.8f, 0.8f}, {0.5f, 0, 0.8f}, 4, {1, 0, 0});
  s.camera.eye = {0, 1, 0.98f};
  s.camera.target = {0, 0.6f, -1};
  s.camera.fov_y_deg = 80;
  s.has_camera = true;
  return s;
}

// Path-traced mean outgoing radiance over the open part of side (patch, front) as the world's
// OpenArea defines it: uniform points on the patch, those in buried cells rejected, each with
// a cosine-distributed direction (what the solver's Le + Ld of that side estimates).
inline PatchEstimate open_part_radiance(const PathTracer& tracer, size_t patch, bool front, int samples, Rng& rng) {
  const World& world = tracer.world();
  const size_t side = side_index(patch, front);
  Rgbd sum, sum_sq;
  int n = 0;
  for (int k = 0; k < 50 * samples && n < samples; ++k) {
    const auto [b1, b2] = sample_uniform_triangle(rng.uniform(), rng.uniform());
    if (!world.open_area().open(side, b1, b2)) continue;
    const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(patch), b1, b2, front);
    const Vec3 wo = normalize(Frame(x.ng).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform())));
    const Rgb L = tracer.outgoing_radiance(x, wo, rng, true);
    sum += L;
    sum_sq += L * L;
    ++n;
  }
  PatchEstimate out;
  if (n < 2) return out;
  out.mean = sum.to_rgb(1.0 / n);
  auto se = [&](double s, double q) {
    const double mean = s / n;
    return static_cast<float>(std::sqrt(std::max(0.0, (q / n - mean * mean) * n / (n - 1.0)) / n));
  };
  out.std_error = Rgb{se(sum.r, sum_sq.r), se(sum.g, sum_sq.g), se(sum.b, sum_sq.b)};
  return out;
}

}  // namespace metrolux::test
