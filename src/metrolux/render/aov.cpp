#include "metrolux/render/aov.h"

#include "metrolux/render/surface_point.h"

#include <algorithm>

namespace metrolux {

Image render_first_hit_aov(const World& world, const Camera& camera, FirstHitAov aov, FilmOptions film) {
  film.passes = 1;
  film.time_budget_seconds = 0;
  film.compute_variance = false;
  const CameraRays rays = camera.rays();
  const FilmResult result = render_film(camera.width, camera.height, film, [&](float px, float py, Rng&) -> Rgb {
    Ray ray{rays.eye, rays.direction(px, py)};
    Hit hit;
    if (!world.caster().intersect(ray, hit)) return Rgb{0.0f};
    if (aov == FirstHitAov::albedo) {
      const Material& m = world.material(hit.prim);
      const SurfaceHit y = surface_hit(hit);  // the texel at the hit (world/surface_texture.h)
      const AlbedoTint t = world.textures().at(y.patch, y.b1, y.b2, y.distance);
      const Rgb a = m.kd * t.kd + m.ks * t.ks;
      return {std::clamp(a.r, 0.0f, 1.0f), std::clamp(a.g, 0.0f, 1.0f), std::clamp(a.b, 0.0f, 1.0f)};
    }
    const SurfacePoint x = make_surface_point(world, hit);
    const Vec3 n = x.shading.n;
    return {n.x, n.y, n.z};
  });
  return result.image;
}

}  // namespace metrolux
