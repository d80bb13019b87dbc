#include "metrolux/scene/scene.h"

namespace metrolux {

Camera frame_camera(const Bounds& b, int width, int height) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fov_y_deg = 40.0f;
  Vec3 c = b.center();
  float radius = std::max(0.5f * b.diagonal(), 1e-6f);
  float dist = radius / std::sin(0.5f * cam.fov_y_deg * kPi / 180.0f);
  cam.target = c;
  cam.eye = c + Vec3{0, 0, dist};
  cam.up = {0, 1, 0};
  return cam;
}

SceneSummary summarize(const Scene& scene) {
  SceneSummary s;
  s.triangles = scene.mesh.triangle_count();
  s.vertices = scene.mesh.vertex_count();
  s.materials = scene.materials.size();
  s.bounds = bounds_of(scene.mesh);
  Rgbd power;
  for (size_t i = 0; i < s.triangles; ++i) {
    float a = scene.mesh.area(i);
    s.area += a;
    const Material& m = scene.material_of(i);
    if (m.is_emissive()) {
      ++s.emissive_triangles;
      power += m.Le * (kPi * a * (m.two_sided_emission ? 2.0f : 1.0f));
    }
  }
  s.emitted_power = power.to_rgb();
  return s;
}

}  // namespace metrolux
