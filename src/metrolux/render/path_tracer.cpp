#include "metrolux/render/path_tracer.h"

#include "metrolux/math/sampling.h"
#include "metrolux/render/primary_wave.h"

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
  ShadowWave shadows;
  std::vector<DeferredTerm> terms;
  outgoing_terms(x0, wo0, rng, include_emission, stop, shadows, terms);
  shadows.cast(world_->caster());
  return deferred_sum(terms, shadows, direct);
}

void PathTracer::outgoing_terms(const SurfacePoint& x0, Vec3 wo0, Rng& rng, bool include_emission,
                                const PathStop* stop, ShadowWave& shadows, std::vector<DeferredTerm>& terms) const {
  const World& world = *world_;
  if (include_emission) terms.push_back({emitted_radiance(world, x0.patch, x0.front)});

  SurfacePoint x = x0;
  Vec3 wo = wo0;
  Rgb beta{1.0f};  // path throughput: product of f cos / pdf_w (and 1/q of Russian roulette)
  for (int bounce = 0; bounce < options_.max_depth; ++bounce) {
    // --- next-event estimation: emitter sample, MIS-weighted against BRDF sampling -----------
    {
      const double u_select = rng.uniform_double();
      const float u1 = rng.uniform(), u2 = rng.uniform();
      Rgb value;
      Ray shadow;
      if (!emitters_.empty() &&
          emitter_sample_unshadowed(world, x, wo, emitters_.sample(u_select, u1, u2), /*mis=*/true, value, shadow))
        terms.push_back({beta * value, shadows.add(shadow), bounce == 0});
    }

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
      terms.push_back({beta * Le * w, -1, bounce == 0});
    }
    const SurfaceHit y_hit = surface_hit(hit);

    // --- the final gather's early end: the reflected radiance of y is known ----------------
    Rgb reflected;
    if (stop && stop->stop(y_hit, -s.wi_world, hit.t, reflected)) {
      terms.push_back({beta * reflected});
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
}

FilmResult PathTracer::render(const Camera& camera) const {
  const CameraRays rays = camera.rays();
  const World& world = *world_;
  return render_film(
      camera.width, camera.height, options_.film,
      [&](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb>) {
        const size_t m = samples.size();
        PrimaryWave wave;
        wave.cast(world, rays, samples);
        ShadowWave shadows;
        std::vector<DeferredTerm> terms;
        std::vector<size_t> begin(m + 1);
        for (size_t i = 0; i < m; ++i) {
          begin[i] = terms.size();
          if (wave.hits[i].valid())
            outgoing_terms(make_surface_point(world, wave.hits[i]), -wave.rays[i].dir, rng, true, nullptr, shadows, terms);
        }
        begin[m] = terms.size();
        shadows.cast(world.caster());
        for (size_t i = 0; i < m; ++i)
          L[i] = deferred_sum(std::span<const DeferredTerm>(terms.data() + begin[i], begin[i + 1] - begin[i]), shadows);
      },
      kWaveSamples);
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
