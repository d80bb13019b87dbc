#include "metrolux/render/direct.h"

#include "metrolux/math/sampling.h"

namespace metrolux {

bool emitter_sample_unshadowed(const World& world, const EmitterSampler& emitters, const SurfacePoint& x, Vec3 wo_world,
                               Rng& rng, bool mis, Rgb& value, Ray& shadow) {
  const double u_select = rng.uniform_double();
  const float u1 = rng.uniform(), u2 = rng.uniform();
  return !emitters.empty() &&
         emitter_sample_unshadowed(world, x, wo_world, emitters.sample(u_select, u1, u2), mis, value, shadow);
}

namespace {
// The environment's sample (docs/DESIGN.md §2.6): the direction itself, its shadow ray ending at
// the sphere that holds the scene inside the enclosure (World::sky_distance).
bool environment_sample_unshadowed(const World& world, const SurfacePoint& x, Vec3 wo_world, const EmitterSample& y,
                                   bool mis, Rgb& value, Ray& shadow) {
  const Vec3 wi = y.direction;
  if (!(y.pdf_w > 0) || !std::isfinite(y.pdf_w) || is_black(y.Le)) return false;
  float cos_x = 0, pdf_w_brdf = 0;
  const Rgb f = eval_brdf_pdf(world, x, wi, wo_world, &cos_x, &pdf_w_brdf);
  if (is_black(f) || !(cos_x > 0)) return false;
  shadow = Ray{};
  shadow.org = offset_origin(x.position, x.ng, wi, world.scene_scale());
  const float t = world.sky_distance(shadow.org, wi);
  if (!(t > 0)) return false;
  shadow.dir = wi * t;
  shadow.tnear = 0.0f;
  shadow.tfar = 1.0f;
  if (!is_finite(shadow.dir)) return false;
  const float weight = mis ? power_heuristic(y.pdf_w, pdf_w_brdf) : 1.0f;
  value = f * y.Le * (cos_x * weight / y.pdf_w);
  return true;
}

// A point or spot light's sample (docs/DESIGN.md §2.7): f I(-wi) cos_x / (r^2 pmf), weight 1 (no
// BRDF sample finds a delta light), the shadow ray to the light's position.
bool point_light_sample_unshadowed(const World& world, const SurfacePoint& x, Vec3 wo_world, const EmitterSample& y,
                                   Rgb& value, Ray& shadow) {
  const Vec3 d = y.point - x.position;
  const float r2 = dot(d, d);
  if (!(r2 > 0) || !std::isfinite(r2) || !(y.pdf_w > 0)) return false;
  const Vec3 wi = d / std::sqrt(r2);
  const Rgb I = y.light->intensity_toward(-wi);
  if (is_black(I)) return false;
  float cos_x = 0, pdf_w_brdf = 0;
  const Rgb f = eval_brdf_pdf(world, x, wi, wo_world, &cos_x, &pdf_w_brdf);
  if (is_black(f) || !(cos_x > 0)) return false;
  shadow = Ray{};
  shadow.org = offset_origin(x.position, x.ng, wi, world.scene_scale());
  shadow.dir = y.point - shadow.org;
  shadow.tnear = 0.0f;
  shadow.tfar = 0.9999f;
  if (!is_finite(shadow.dir)) return false;
  value = f * I * (cos_x / (r2 * y.pdf_w));
  return true;
}
}  // namespace

bool emitter_sample_unshadowed(const World& world, const SurfacePoint& x, Vec3 wo_world, const EmitterSample& y,
                               bool mis, Rgb& value, Ray& shadow) {
  if (y.environment) return environment_sample_unshadowed(world, x, wo_world, y, mis, value, shadow);
  if (y.light) return point_light_sample_unshadowed(world, x, wo_world, y, value, shadow);
  const Vec3 d = y.point - x.position;
  const float r2 = dot(d, d);
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  const float r = std::sqrt(r2);
  const Vec3 wi = d / r;
  const float cos_y = -dot(wi, y.normal);
  if (!(cos_y > 0)) return false;
  float cos_x = 0, pdf_w_brdf = 0;
  const Rgb f = eval_brdf_pdf(world, x, wi, wo_world, &cos_x, &pdf_w_brdf);
  if (is_black(f) || !(cos_x > 0)) return false;

  // Shadow ray between the two offset points (both pushed off their surfaces).
  shadow = Ray{};
  shadow.org = offset_origin(x.position, x.ng, wi, world.scene_scale());
  const Vec3 target = offset_origin(y.point, y.normal, y.normal, world.scene_scale());
  shadow.dir = target - shadow.org;
  shadow.tnear = 0.0f;
  shadow.tfar = 0.9999f;
  if (!is_finite(shadow.dir)) return false;

  const float pdf_w_emitter = y.pdf_a * r2 / cos_y;  // area -> solid angle at x
  if (!(pdf_w_emitter > 0) || !std::isfinite(pdf_w_emitter)) return false;
  float weight = 1.0f;
  if (mis) weight = power_heuristic(pdf_w_emitter, pdf_w_brdf);
  value = f * y.Le * (cos_x * weight / pdf_w_emitter);
  return true;
}

float emitter_pdf_w(const World& world, const EmitterSampler& emitters, Vec3 from, const Hit& hit, Vec3 dir) {
  // The sky by the ray's own direction, the one its radiance was looked up by (emitted_radiance):
  // a direction recomputed from the hit point could fall on the other side of the sun's rim.
  if (world.is_sky(hit.prim)) return emitters.environment_pdf_w(normalize(dir));  // docs/DESIGN.md §2.6
  const float pdf_a = emitters.pdf_a(hit.prim, hit.front);
  if (!(pdf_a > 0)) return 0.0f;
  const PatchGeometry& g = world.patch(hit.prim);
  const Vec3 d = g.point(hit.b1, hit.b2) - from;
  const float r2 = dot(d, d);
  if (!(r2 > 0)) return 0.0f;
  const float cos_y = std::abs(dot(d, g.normal)) / std::sqrt(r2);
  if (!(cos_y > 0)) return 0.0f;
  return pdf_a * r2 / cos_y;
}

void DirectWave::reset(const World& world, const EmitterSampler& emitters) {
  world_ = &world;
  emitters_ = &emitters;
  points_.clear();
  samples_.clear();
  shadows_.clear();
  rays_.clear();
}

size_t DirectWave::add(const SurfacePoint& x, Vec3 wo_world, Rng& rng, int samples, DirectStrategy strategy) {
  const World& world = *world_;
  if (samples < 1) samples = 1;
  const bool mis = strategy == DirectStrategy::mis;
  Point p;
  p.begin = static_cast<uint32_t>(samples_.size());
  p.samples = samples;
  for (int k = 0; k < samples; ++k) {
    if (strategy != DirectStrategy::brdf_only) {  // emitter technique: 4 numbers
      Sample e;
      Ray shadow;
      e.counts = emitter_sample_unshadowed(world, *emitters_, x, wo_world, rng, mis, e.value, shadow);
      if (e.counts) e.shadow = shadows_.add(shadow);
      samples_.push_back(e);
    }
    if (strategy != DirectStrategy::emitter_only) {  // BRDF technique: 3 numbers
      Sample b;
      BrdfSampleWorld s;
      b.counts = sample_brdf(world, x, wo_world, rng, s);
      if (b.counts) {
        b.value = s.f;
        b.pdf_w = s.pdf_w;
        b.cos_i = s.cos_i;
        b.mis = mis && !s.delta;  // a delta lobe's direction is found by no emitter sample
        b.from = x.position;
        b.ray = static_cast<int32_t>(rays_.size());
        rays_.push_back(spawn_ray(world, x, s.wi_world));
      }
      samples_.push_back(b);
    }
  }
  p.end = static_cast<uint32_t>(samples_.size());
  points_.push_back(p);
  return points_.size() - 1;
}

void DirectWave::cast() {
  hits_.resize(rays_.size());
  world_->caster().intersect_many(rays_, hits_);
  shadows_.cast(world_->caster());
}

Rgb DirectWave::brdf_value(const Sample& s) const {
  const Hit& hit = hits_[static_cast<size_t>(s.ray)];
  if (!hit.valid()) return Rgb{0.0f};
  const Rgb Le = emitted_radiance(*world_, hit, rays_[static_cast<size_t>(s.ray)].dir);
  if (is_black(Le)) return Rgb{0.0f};
  float weight = 1.0f;
  if (s.mis)
    weight = power_heuristic(s.pdf_w,
                             emitter_pdf_w(*world_, *emitters_, s.from, hit, rays_[static_cast<size_t>(s.ray)].dir));
  return s.value * Le * (s.cos_i * weight / s.pdf_w);
}

Rgb DirectWave::value(size_t point) const {
  const Point& p = points_[point];
  Rgb sum{0.0f};
  for (uint32_t i = p.begin; i < p.end; ++i) {
    const Sample& s = samples_[i];
    if (!s.counts) continue;  // adds 0, as estimate_direct's sum of a 0 contribution
    if (s.ray >= 0) {
      sum += brdf_value(s);
    } else if (shadows_.free(s.shadow)) {
      sum += s.value;
    }
  }
  return sum / static_cast<float>(p.samples);
}

Rgb estimate_direct(const World& world, const EmitterSampler& emitters, const SurfacePoint& x, Vec3 wo_world, Rng& rng,
                    int samples, DirectStrategy strategy) {
  DirectWave wave(world, emitters);
  const size_t i = wave.add(x, wo_world, rng, samples, strategy);
  wave.cast();
  return wave.value(i);
}

}  // namespace metrolux
