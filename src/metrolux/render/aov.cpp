#include "metrolux/render/aov.h"

#include "metrolux/render/surface_point.h"

#include <algorithm>

namespace metrolux {

namespace {

// The value of `aov` for a camera ray's first hit.
Rgb first_hit_value(const World& world, const Ray& ray, const Hit& hit, FirstHitAov aov) {
  switch (aov) {
    case FirstHitAov::albedo: {
      const Material& m = world.material(hit.prim);
      const SurfaceHit y = surface_hit(hit);  // the texel at the hit (world/surface_texture.h)
      const AlbedoTint t = world.textures().at(y.patch, y.b1, y.b2, y.distance);
      const Rgb a = m.kd * t.kd + m.ks * t.ks;
      return {std::clamp(a.r, 0.0f, 1.0f), std::clamp(a.g, 0.0f, 1.0f), std::clamp(a.b, 0.0f, 1.0f)};
    }
    case FirstHitAov::depth:
      return Rgb{hit.t * length(ray.dir)};
    case FirstHitAov::emission:
      return emitted_radiance(world, hit, ray.dir);
    case FirstHitAov::normal:
      break;
  }
  const Vec3 n = make_surface_point(world, hit).shading.n;
  return {n.x, n.y, n.z};
}

// One film whose camera samples give `main` as the value and `second` as the aux value.
FilmResult first_hit_film(const World& world, const Camera& camera, FirstHitAov main, FirstHitAov second,
                          FilmOptions film) {
  film.passes = 1;
  film.time_budget_seconds = 0;
  film.compute_variance = false;
  const CameraRays rays = camera.rays();
  return render_film(camera.width, camera.height, film, [&](float px, float py, Rng&, Rgb& aux) -> Rgb {
    Ray ray{rays.eye, rays.direction(px, py)};
    Hit hit;
    if (!world.caster().intersect(ray, hit)) return Rgb{0.0f};
    if (second != main) aux = first_hit_value(world, ray, hit, second);
    return first_hit_value(world, ray, hit, main);
  });
}

}  // namespace

Image render_first_hit_aov(const World& world, const Camera& camera, FirstHitAov aov, FilmOptions film) {
  return first_hit_film(world, camera, aov, aov, film).image;
}

FirstHitGuides render_first_hit_guides(const World& world, const Camera& camera, FilmOptions film) {
  FirstHitGuides g;
  FilmResult a = first_hit_film(world, camera, FirstHitAov::albedo, FirstHitAov::normal, film);
  FilmResult b = first_hit_film(world, camera, FirstHitAov::depth, FirstHitAov::emission, film);
  g.albedo = std::move(a.image);
  g.normal = std::move(a.aux);
  g.depth = std::move(b.image);
  g.emission = std::move(b.aux);
  return g;
}

}  // namespace metrolux
