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
  PathWave wave;
  wave.reset(*this, stop);
  wave.add(x0, wo0, &rng, include_emission);
  wave.trace();
  wave.cast_shadows();
  return wave.radiance(0, direct);
}

void PathWave::reset(const PathTracer& tracer, const PathStop* stop) {
  tracer_ = &tracer;
  stop_ = stop;
  paths_.clear();
  traced_ = 0;
  terms_.clear();
  shadows_.clear();
}

size_t PathWave::add(const SurfacePoint& x, Vec3 wo_world, Rng* rng, bool include_emission, bool may_stop) {
  const uint32_t i = static_cast<uint32_t>(paths_.size());
  Path p;
  p.x = x;
  p.wo = wo_world;
  p.rng = rng;
  p.may_stop = may_stop;
  paths_.push_back(p);
  if (include_emission)
    terms_.push_back({{emitted_radiance(tracer_->world(), x.patch, x.front, x.b1, x.b2, -wo_world)}, i});
  return i;
}

void PathWave::trace() {
  const World& world = tracer_->world();
  const EmitterSampler& emitters = tracer_->emitters();
  const PathTracerOptions& options = tracer_->options();
  active_.clear();
  for (size_t i = traced_; i < paths_.size(); ++i) active_.push_back(static_cast<uint32_t>(i));
  traced_ = paths_.size();
  for (int bounce = 0; bounce < options.max_depth && !active_.empty(); ++bounce) {
    // --- per path: next-event estimation (an emitter sample, MIS-weighted against BRDF
    // sampling; its shadow ray queued) and the BRDF sample that continues the path ---------
    next_.clear();
    rays_.clear();
    for (const uint32_t i : active_) {
      Path& p = paths_[i];
      Rng& rng = *p.rng;
      Rgb value;
      Ray shadow;
      if (emitter_sample_unshadowed(world, emitters, p.x, p.wo, rng, /*mis=*/true, value, shadow))
        terms_.push_back({{p.beta * value, shadows_.add(shadow), bounce == 0}, i});
      if (!sample_brdf(world, p.x, p.wo, rng, p.s)) continue;
      if (!solution_carries(world, p.x, p.s)) p.may_stop = false;
      p.beta *= p.s.f * (p.s.cos_i / p.s.pdf_w);
      if (is_black(p.beta) || !is_finite(p.beta)) continue;
      next_.push_back(i);
      rays_.push_back(spawn_ray(world, p.x, p.s.wi_world));
    }
    // --- the bounce's BRDF rays in one stream ------------------------------------------------
    hits_.resize(rays_.size());
    intersect_incoherent(world.caster(), rays_, hits_);
    active_.clear();
    for (size_t k = 0; k < next_.size(); ++k) {
      const uint32_t i = next_[k];
      Path& p = paths_[i];
      const Hit& hit = hits_[k];
      if (!hit.valid()) continue;
      // --- the emission the BRDF sample lands on --------------------------------------------
      const Rgb Le = emitted_radiance(world, hit, p.s.wi_world);
      if (!is_black(Le)) {
        // A delta lobe's direction is found by no emitter sample: weight 1.
        const float w =
            p.s.delta ? 1.0f
                      : power_heuristic(p.s.pdf_w, emitter_pdf_w(world, emitters, p.x.position, hit, p.s.wi_world));
        terms_.push_back({{p.beta * Le * w, -1, bounce == 0}, i});
      }
      const SurfaceHit y_hit = surface_hit_indirect(hit);
      // --- the final gather's early end: the reflected radiance of y is known --------------
      Rgb reflected;
      if (stop_ && p.may_stop && stop_->stop(y_hit, -p.s.wi_world, hit.t, reflected)) {
        terms_.push_back({{p.beta * reflected}, i});
        continue;
      }
      const SurfacePoint y = make_surface_point(world, y_hit);
      // --- Russian roulette ---------------------------------------------------------------------
      const float u_rr = p.rng->uniform();  // drawn every bounce: stream layout independent of depth
      if (bounce + 1 >= options.rr_start_bounce) {
        const float q = std::min(0.95f, max_component(p.beta));
        if (!(u_rr < q)) continue;
        p.beta = p.beta / q;
      }
      p.x = y;
      p.wo = -p.s.wi_world;
      active_.push_back(i);
    }
  }
}

void PathWave::cast_shadows() {
  shadows_.cast(tracer_->world().caster());
  for (Path& p : paths_) p.sum = p.direct = Rgb{0.0f};
  for (const Term& t : terms_) {
    if (!shadows_.free(t.term.shadow)) continue;
    Path& p = paths_[t.path];
    p.sum += t.term.value;
    if (t.term.direct) p.direct += t.term.value;
  }
}

FilmResult PathTracer::render(const Camera& camera) const {
  const CameraRays rays = camera.rays();
  const World& world = *world_;
  return render_film(
      camera.width, camera.height, options_.film,
      [&](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb>) {
        const size_t m = samples.size();
        thread_local PrimaryWave primary;  // buffers reused block after block
        thread_local PathWave paths;
        thread_local std::vector<Rng> path_rng;
        primary.cast(world, rays, samples);
        paths.reset(*this, nullptr);
        path_rng.clear();
        path_rng.reserve(m);  // no reallocation: the wave keeps pointers to them
        for (size_t i = 0; i < m; ++i) {
          if (!primary.hits[i].valid()) continue;
          path_rng.push_back(path_stream(rng));
          paths.add(make_surface_point(world, primary.hits[i]), -primary.rays[i].dir, &path_rng.back(), true);
        }
        paths.trace();
        paths.cast_shadows();
        size_t path = 0;
        for (size_t i = 0; i < m; ++i)
          if (primary.hits[i].valid()) L[i] = paths.radiance(path++);
      },
      kWaveSamples);
}

PatchEstimate estimate_patch_radiance(const PathTracer& tracer, size_t patch, bool front, int samples, Rng& rng,
                                      bool include_emission) {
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
