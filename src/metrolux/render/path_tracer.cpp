#include "metrolux/render/path_tracer.h"

#include "metrolux/math/sampling.h"

namespace metrolux {

PathTracer::PathTracer(const World& world, const PathTracerOptions& options)
    : world_(&world), options_(options), emitters_(world) {}

Rgb PathTracer::radiance(const Ray& ray, Rng& rng) const {
  Hit hit;
  if (!world_->caster().intersect(ray, hit)) return Rgb{0.0f};
  const SurfacePoint x = make_surface_point(*world_, hit);
  return outgoing_radiance(x, -ray.dir, rng, true);
}

Rgb PathTracer::outgoing_radiance(const SurfacePoint& x0, Vec3 wo0, Rng& rng, bool include_emission,
                                  const PathStop* stop, Rgb* direct) const {
  const World& world = *world_;
  Rgb L{0.0f};
  if (include_emission) L += emitted_radiance(world, x0.patch, x0.front);

  SurfacePoint x = x0;
  Vec3 wo = wo0;
  Rgb beta{1.0f};  // path throughput: product of f cos / pdf_w (and 1/q of Russian roulette)
  if (direct) *direct = Rgb{0.0f};
  for (int bounce = 0; bounce < options_.max_depth; ++bounce) {
    // --- next-event estimation: emitter sample, MIS-weighted against BRDF sampling -----------
    const Rgb nee = beta * emitter_sample_contribution(world, emitters_, x, wo, rng, /*mis=*/true);
    L += nee;
    if (direct && bounce == 0) *direct += nee;

    // --- BRDF sample: continues the path, and collects emission it lands on ------------------
    BrdfSampleWorld s;
    if (!sample_brdf(world, x, wo, rng, s)) break;
    beta *= s.f * (s.cos_i / s.pdf_w);
    if (is_black(beta) || !is_finite(beta)) break;
    Hit hit;
    if (!world.caster().intersect(spawn_ray(world, x, s.wi_world), hit)) break;
    const Rgb Le = emitted_radiance(world, hit.prim, hit.front);
    if (!is_black(Le)) {
      const float w = power_heuristic(s.pdf_w, emitter_pdf_w(world, emitters_, x.position, hit));
      L += beta * Le * w;
      if (direct && bounce == 0) *direct += beta * Le * w;
    }
    const SurfaceHit y_hit = surface_hit(hit);

    // --- the final gather's early end: the reflected radiance of y is known ----------------
    Rgb reflected;
    if (stop && stop->stop(y_hit, -s.wi_world, hit.t, reflected)) {
      L += beta * reflected;
      break;
    }
    const SurfacePoint y = make_surface_point(world, y_hit);

    // --- Russian roulette -----------------------------------------------------------------------
    const float u_rr = rng.uniform();  // drawn every bounce: stream layout independent of depth
    if (bounce + 1 >= options_.rr_start_bounce) {
      const float q = std::min(0.95f, max_component(beta));
      if (!(u_rr < q)) break;
      beta = beta / q;
    }
    x = y;
    wo = -s.wi_world;
  }
  return L;
}

FilmResult PathTracer::render(const Camera& camera) const {
  const CameraRays rays = camera.rays();
  return render_film(camera.width, camera.height, options_.film, [&](float px, float py, Rng& rng) {
    Ray ray;
    ray.org = rays.eye;
    ray.dir = rays.direction(px, py);
    if (!is_finite(ray.dir)) return Rgb{0.0f};
    return radiance(ray, rng);
  });
}

PatchEstimate estimate_patch_radiance(const PathTracer& tracer, size_t patch, bool front, int samples,
                                      Rng& rng, bool include_emission) {
  PatchEstimate out;
  if (samples < 1) return out;
  Rgbd sum, sum_sq;
  for (int k = 0; k < samples; ++k) {
    const auto [b1, b2] = sample_uniform_triangle(rng.uniform(), rng.uniform());
    const SurfacePoint x = make_surface_point(tracer.world(), static_cast<uint32_t>(patch), b1, b2, front);
    // Cosine-distributed about the geometric normal of the side.
    const Vec3 wo = normalize(Frame(x.ng).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform())));
    const Rgb L = tracer.outgoing_radiance(x, wo, rng, include_emission);
    sum += L;
    sum_sq += L * L;
  }
  const double n = samples;
  out.mean = sum.to_rgb(1.0 / n);
  auto se = [&](double s, double q) {
    if (samples < 2) return 0.0f;
    const double mean = s / n;
    return static_cast<float>(std::sqrt(std::max(0.0, (q / n - mean * mean) * n / (n - 1)) / n));
  };
  out.std_error = Rgb{se(sum.r, sum_sq.r), se(sum.g, sum_sq.g), se(sum.b, sum_sq.b)};
  return out;
}

}  // namespace metrolux
