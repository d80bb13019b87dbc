#include "metrolux/render/framing.h"

#include "metrolux/raycast/raycaster.h"
#include "metrolux/scene/scene.h"
#include "metrolux/world/world.h"

#include <fmt/format.h>

#include <cmath>

namespace metrolux {

namespace {
constexpr int kTestRays = 16;  // per image side
constexpr float kInteriorFovDeg = 60.0f;

// Casts the primary rays through the centres of an n x n grid over the image and calls
// on_hit(hit) for each that hits; returns how many did.
template <typename OnHit>
int probe_grid(const RayCaster& caster, const Camera& camera, int n, OnHit&& on_hit) {
  int hits = 0;
  const CameraRays rays = camera.rays();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float px = (static_cast<float>(x) + 0.5f) * static_cast<float>(camera.width) / n;
      const float py = (static_cast<float>(y) + 0.5f) * static_cast<float>(camera.height) / n;
      Ray ray{rays.eye, rays.direction(px, py)};
      Hit hit;
      if (!caster.intersect(ray, hit)) continue;
      ++hits;
      on_hit(hit);
    }
  return hits;
}

// Primary rays of a kTestRays^2 grid: how many hit, how many of those on a front side.
void count_hits(const RayCaster& caster, const Camera& camera, int& hits, int& front) {
  front = 0;
  hits = probe_grid(caster, camera, kTestRays, [&](const Hit& hit) { front += hit.front; });
}
}  // namespace

Framing frame_scene_camera(const TriangleMesh& mesh, int width, int height) {
  Framing f;
  const Bounds bounds = bounds_of(mesh);
  const Camera outside = frame_camera(bounds, width, height);
  f.camera = outside;
  if (bounds.empty() || mesh.triangle_count() == 0) return f;
  const Vec3 c = bounds.center();
  const float dist = length(outside.eye - c);
  std::vector<Camera> candidates;
  for (Vec3 dir : {Vec3{0, 0, 1}, Vec3{0, 0, -1}, Vec3{1, 0, 0}, Vec3{-1, 0, 0}}) {
    Camera cam = outside;
    cam.eye = c + dir * dist;
    candidates.push_back(cam);
  }
  for (float side : {1.0f, -1.0f}) {
    Camera cam = outside;
    cam.eye = c + Vec3{0, 0, side * 0.4f * bounds.extent().z};
    cam.target = cam.eye - Vec3{0, 0, side};
    cam.fov_y_deg = kInteriorFovDeg;
    candidates.push_back(cam);
  }
  const auto caster = make_embree_caster(mesh);
  for (size_t k = 0; k < candidates.size(); ++k) {
    int hits = 0, front = 0;
    count_hits(*caster, candidates[k], hits, front);
    if (hits > 0 && 2 * front >= hits) {
      f.camera = candidates[k];
      f.candidate = static_cast<int>(k);
      f.interior = k >= 4;
      f.hits = hits;
      f.front_hits = front;
      return f;
    }
  }
  return f;
}

std::string diagnose_black_image(const World& world, const Camera& camera) {
  constexpr int n = 32;
  int emissive = 0;
  const int hits = probe_grid(world.caster(), camera, n,
                              [&](const Hit& hit) { emissive += world.material(hit.prim).emits_from(hit.front); });
  if (hits == 0) return "the camera sees no geometry at all: check --eye, --target and --fov (or the scene's camera)";
  if (emissive == 0)
    return fmt::format(
        "the camera sees {} of {} sample points on surfaces, none of which receives light: is the "
        "camera outside a closed scene (seeing the unlit outside of its walls)? Try --eye inside "
        "it, or check that the emitters face the part of the scene the camera sees",
        hits, n * n);
  return "the camera sees emitters but the image is black: the budget may be too small (--rays, --spp)";
}

}  // namespace metrolux
