#include "metrolux/render/direct.h"

#include "metrolux/math/sampling.h"

namespace metrolux {

Rgb emitter_sample_contribution(const World& world, const EmitterSampler& emitters,
                                const SurfacePoint& x, Vec3 wo_world, Rng& rng, bool mis) {
  const double u_select = rng.uniform_double();
  const float u1 = rng.uniform(), u2 = rng.uniform();
  if (emitters.empty()) return Rgb{0.0f};
  return emitter_sample_contribution(world, emitters, x, wo_world, emitters.sample(u_select, u1, u2), mis);
}

Rgb emitter_sample_contribution(const World& world, const EmitterSampler& /*emitters*/, const SurfacePoint& x,
                                Vec3 wo_world, const EmitterSample& y, bool mis) {
  const Vec3 d = y.point - x.position;
  const float r2 = dot(d, d);
  if (!(r2 > 0) || !std::isfinite(r2)) return Rgb{0.0f};
  const float r = std::sqrt(r2);
  const Vec3 wi = d / r;
  const float cos_y = -dot(wi, y.normal);
  if (!(cos_y > 0)) return Rgb{0.0f};
  float cos_x = 0, pdf_w_brdf = 0;
  const Rgb f = eval_brdf_pdf(world, x, wi, wo_world, &cos_x, &pdf_w_brdf);
  if (is_black(f) || !(cos_x > 0)) return Rgb{0.0f};

  // Shadow ray between the two offset points (both pushed off their surfaces).
  Ray shadow;
  shadow.org = offset_origin(x.position, x.ng, wi, world.scene_scale());
  const Vec3 target = offset_origin(y.point, y.normal, y.normal, world.scene_scale());
  shadow.dir = target - shadow.org;
  shadow.tnear = 0.0f;
  shadow.tfar = 0.9999f;
  if (!is_finite(shadow.dir) || world.caster().occluded(shadow)) return Rgb{0.0f};

  const float pdf_w_emitter = y.pdf_a * r2 / cos_y;  // area -> solid angle at x
  if (!(pdf_w_emitter > 0) || !std::isfinite(pdf_w_emitter)) return Rgb{0.0f};
  float weight = 1.0f;
  if (mis) weight = power_heuristic(pdf_w_emitter, pdf_w_brdf);
  return f * y.Le * (cos_x * weight / pdf_w_emitter);
}

float emitter_pdf_w(const World& world, const EmitterSampler& emitters, Vec3 from, const Hit& hit) {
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

namespace {

// One BRDF-sampling contribution toward emitters: Le * f * cos / pdf_w, weighted by the power
// heuristic against the emitter technique if `mis`.
Rgb brdf_sample_contribution(const World& world, const EmitterSampler& emitters, const SurfacePoint& x,
                             Vec3 wo_world, Rng& rng, bool mis) {
  BrdfSampleWorld s;
  if (!sample_brdf(world, x, wo_world, rng, s)) return Rgb{0.0f};
  Hit hit;
  if (!world.caster().intersect(spawn_ray(world, x, s.wi_world), hit)) return Rgb{0.0f};
  const Rgb Le = emitted_radiance(world, hit.prim, hit.front);
  if (is_black(Le)) return Rgb{0.0f};
  float weight = 1.0f;
  if (mis) weight = power_heuristic(s.pdf_w, emitter_pdf_w(world, emitters, x.position, hit));
  return s.f * Le * (s.cos_i * weight / s.pdf_w);
}

}  // namespace

Rgb estimate_direct(const World& world, const EmitterSampler& emitters, const SurfacePoint& x,
                    Vec3 wo_world, Rng& rng, int samples, DirectStrategy strategy) {
  if (samples < 1) samples = 1;
  const bool mis = strategy == DirectStrategy::mis;
  Rgb sum{0.0f};
  for (int k = 0; k < samples; ++k) {
    if (strategy != DirectStrategy::brdf_only)
      sum += emitter_sample_contribution(world, emitters, x, wo_world, rng, mis);
    if (strategy != DirectStrategy::emitter_only)
      sum += brdf_sample_contribution(world, emitters, x, wo_world, rng, mis);
  }
  return sum / static_cast<float>(samples);
}

}  // namespace metrolux
