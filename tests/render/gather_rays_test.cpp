// The final gather's first bounce (render/gather.h gather_reflected_radiance): one emitter
// sample and n stratified BRDF samples, MIS weights with the sample counts. Without a stop it is
// a path tracer with n BRDF samples at the first vertex, so its mean must equal
// PathTracer::outgoing_radiance's at the same point (weights that do not sum to 1 move it by
// tens of percent where both techniques matter: a glossy highlight), and more rays must not
// raise its variance there; with the solution as its stop, more rays must lower the variance
// per camera sample.
#include "metrolux/render/gather.h"

#include "render_test_scenes.h"

#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace metrolux {
namespace {

struct Moments {
  double mean = 0, var = 0;  // of the luminance of one sample
};

Moments moments(int samples, const std::function<Rgb()>& sample) {
  double s = 0, q = 0;
  for (int i = 0; i < samples; ++i) {
    const double v = luminance(sample());
    s += v;
    q += v * v;
  }
  Moments m;
  m.mean = s / samples;
  m.var = std::max(0.0, q / samples - m.mean * m.mean) * samples / (samples - 1);
  return m;
}

// The built-in Cornell box with a glossy floor (Phong exponent 40): both techniques of the direct
// light matter there, and gather rays from the floor reach glossy and diffuse surfaces.
Scene glossy_floor_cornell() {
  Scene s = make_builtin_scene("cornell");
  const auto glossy = static_cast<uint32_t>(s.materials.size());
  s.materials.push_back({.name = "glossy", .kd = Rgb{0.2f}, .ks = Rgb{0.6f}, .exponent = 40.0f});
  for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
    const auto& tri = s.mesh.triangles[t];
    if (s.mesh.positions[tri[0]].y < 1 && s.mesh.positions[tri[1]].y < 1 && s.mesh.positions[tri[2]].y < 1)
      s.mesh.material_ids[t] = glossy;
  }
  return s;
}

// Where the ray from org along dir lands (wo: back toward org).
SurfacePoint point_along(const World& world, Vec3 org, Vec3 dir, Vec3& wo) {
  Ray ray;
  ray.org = org;
  ray.dir = normalize(dir);
  Hit hit;
  const bool found = world.caster().intersect(ray, hit);
  EXPECT_TRUE(found);
  if (!found) hit = Hit{};
  wo = -ray.dir;
  return make_surface_point(world, hit);
}

// A camera-visible point: where the ray through film position (fx, fy) (fractions) lands.
SurfacePoint visible_point(const World& world, float fx, float fy, Vec3& wo) {
  Camera cam = world.scene().camera;
  cam.width = cam.height = 64;
  return point_along(world, cam.eye, cam.ray_direction(fx * 64, fy * 64), wo);
}

// A point of the floor (y = 0, clear of both blocks) seen from the direction in which it mirrors
// the light's centroid: the glossy highlight, where both techniques of the direct light weigh.
SurfacePoint highlight_point(const World& world, Vec3& wo) {
  Vec3 centre{0.0f, 0.0f, 0.0f};
  int n = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).is_emissive()) {
      centre += world.patch(p).point(1.0f / 3.0f, 1.0f / 3.0f);
      ++n;
    }
  centre = centre / static_cast<float>(n);
  Vec3 ignored;
  const SurfacePoint x = point_along(world, Vec3{400.0f, 300.0f, 120.0f}, Vec3{0.0f, -1.0f, 0.0f}, ignored);
  const Vec3 to_light = normalize(centre - x.position);
  wo = Vec3{-to_light.x, to_light.y, -to_light.z};
  return x;
}

TEST(GatherRays, StratifiedRaysKeepThePathTracersMean) {
  const World world(glossy_floor_cornell());
  const PathTracer tracer(world, PathTracerOptions{});
  constexpr int kSamples = 40'000;
  // The glossy floor at the light's highlight (both techniques of the direct light weigh there),
  // the floor in front, the red wall.
  const float points[][2] = {{-1.0f, -1.0f}, {0.45f, 0.95f}, {0.08f, 0.5f}};
  for (const auto& p : points) {
    Vec3 wo;
    const SurfacePoint x = p[0] < 0 ? highlight_point(world, wo) : visible_point(world, p[0], p[1], wo);
    Rng rng_pt(11, 1);
    const Moments pt = moments(kSamples, [&] { return tracer.outgoing_radiance(x, wo, rng_pt, false); });
    double var_one = 0;
    for (int n : {1, 4, 5}) {
      SCOPED_TRACE(testing::Message() << "point " << p[0] << "," << p[1] << ", n = " << n);
      Rng rng(12, static_cast<uint64_t>(n));
      const Moments g = moments(kSamples, [&] { return gather_reflected_radiance(tracer, nullptr, x, wo, n, rng); });
      const double sigma = std::sqrt(pt.var / kSamples + g.var / kSamples);
      std::printf("point (%.2f, %.2f) n=%d: gather %.5f (var %.3g), path %.5f (var %.3g), %.2f sigma\n", p[0], p[1], n,
                  g.mean, g.var, pt.mean, pt.var, (g.mean - pt.mean) / sigma);
      EXPECT_GT(pt.mean, 0.0);
      EXPECT_LT(std::abs(g.mean - pt.mean), 4 * sigma);
      // More BRDF samples must never make it noisier (the emitter sample keeps its weight).
      if (n == 1)
        var_one = g.var;
      else
        EXPECT_LT(g.var, var_one);
    }
  }
}

TEST(GatherRays, MoreRaysLowerTheVariancePerCameraSample) {
  WorldOptions wo_options;
  wo_options.tessellation.target_patches = 1500;
  const World world(make_builtin_scene("cornell"), wo_options);
  SolverOptions so;
  so.rays = 200'000;
  const RadianceState state = solve(world, so);
  const SolutionGather gather(world, state, build_smooth_vertices(world.mesh(), kDefaultCreaseAngleDeg));
  const PathTracer tracer(world, PathTracerOptions{});
  // The floor in front of the boxes: its indirect light comes mostly from reading the solution.
  Vec3 wo;
  const SurfacePoint x = visible_point(world, 0.5f, 0.93f, wo);
  constexpr int kSamples = 20'000;
  Rng rng1(13, 1), rng4(13, 4);
  const Moments one = moments(kSamples, [&] { return gather_reflected_radiance(tracer, &gather, x, wo, 1, rng1); });
  const Moments four = moments(kSamples, [&] { return gather_reflected_radiance(tracer, &gather, x, wo, 4, rng4); });
  std::printf("variance per camera sample: 1 ray %.4g, 4 stratified rays %.4g (means %.5f, %.5f)\n", one.var, four.var,
              one.mean, four.mean);
  EXPECT_LT(std::abs(four.mean - one.mean), 4 * std::sqrt(one.var / kSamples + four.var / kSamples));
  // Four independent rays would give 1/4 of the gather's share; the emitter sample's share stays.
  EXPECT_LT(four.var, 0.5 * one.var);
}

}  // namespace
}  // namespace metrolux
