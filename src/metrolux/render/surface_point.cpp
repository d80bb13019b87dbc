#include "metrolux/render/surface_point.h"

#include "metrolux/geometry/barycentric.h"

namespace metrolux {

SurfaceHit surface_hit(const Hit& hit) {
  SurfaceHit y{hit.prim, hit.b1, hit.b2, hit.front, hit.t};
  inset_barycentrics(y.b1, y.b2);  // off the edges: see geometry/barycentric.h
  return y;
}

SurfaceHit surface_hit_indirect(const Hit& hit) {
  SurfaceHit y = surface_hit(hit);
  y.distance *= kIndirectConeScale;
  return y;
}

SurfacePoint make_surface_point(const World& world, uint32_t patch, float b1, float b2, bool front) {
  inset_barycentrics(b1, b2);  // off the edges: see geometry/barycentric.h
  return make_surface_point(world, SurfaceHit{patch, b1, b2, front});
}

SurfacePoint make_surface_point(const World& world, const SurfaceHit& y) {
  SurfacePoint x;
  x.patch = y.patch;
  x.b1 = y.b1;
  x.b2 = y.b2;
  x.front = y.front;
  x.material = world.material_id(y.patch);
  const PatchGeometry& g = world.patch(y.patch);
  x.position = g.point(y.b1, y.b2);
  x.ng = y.front ? g.normal : -g.normal;
  const Vec3 ns = world.shading_normal(y.patch, y.b1, y.b2);  // in the front hemisphere
  x.shading = Frame(y.front ? ns : -ns);
  if (world.textures().textured()) x.tint = world.textures().at(y.patch, y.b1, y.b2, y.distance);
  return x;
}

namespace {
// Both directions above x's side in the geometric and the shading hemisphere.
inline bool same_side(const SurfacePoint& x, Vec3 a_world, Vec3 a_local) {
  return dot(a_world, x.ng) > 0 && a_local.z > 0;
}
// The material's BRDF value f = kd/pi + ks lobe at x with x's texture tint: kd ⊙ tint.kd / pi +
// (f - kd/pi) ⊙ tint.ks (f's glossy part is ks times a scalar lobe). f is 0 exactly where the
// directions are below the surface, and so is the result.
inline Rgb tinted(const World& world, const SurfacePoint& x, Rgb f) {
  if (!world.textures().textured() || is_black(f)) return f;
  const Rgb fd = world.brdfs().material(x.material).kd * kInvPi;
  const Rgb fs = f - fd;
  return fd * x.tint.kd + Rgb{std::max(0.0f, fs.r), std::max(0.0f, fs.g), std::max(0.0f, fs.b)} * x.tint.ks;
}
}  // namespace

bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, Rng& rng,
                 BrdfSampleWorld& out) {
  // Draw the three numbers unconditionally so that the stream position does not depend on
  // which branch is taken (keeps paths comparable between runs and strategies).
  const float u_select = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
  return sample_brdf(world, x, wo_world, u_select, u1, u2, out);
}

bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, float u_select, float u1, float u2,
                 BrdfSampleWorld& out) {
  const Vec3 wo_local = x.shading.to_local(wo_world);
  if (!same_side(x, wo_world, wo_local)) return false;
  Brdfs::Sample s;
  if (!world.brdfs().sample(x.material, wo_local, u_select, u1, u2, s)) return false;
  if (!(s.wo.z > 0) || !(s.pdf_w > 0) || !std::isfinite(s.pdf_w)) return false;
  const Vec3 wi_world = normalize(x.shading.to_world(s.wo));
  if (!is_finite(wi_world) || !(dot(wi_world, x.ng) > 0)) return false;
  out.wi_world = wi_world;
  out.f = tinted(world, x, s.f);
  out.pdf_w = s.pdf_w;
  out.cos_i = s.wo.z;
  return true;
}

Rgb eval_brdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  if (cos_i) *cos_i = 0;
  if (!same_side(x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return Rgb{0.0f};
  if (cos_i) *cos_i = wi_local.z;
  return tinted(world, x, world.brdfs().f(x.material, wi_local, wo_local));
}

Rgb eval_brdf_pdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i,
                  float* pdf_w) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  *cos_i = 0;
  *pdf_w = 0;
  if (!same_side(x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return Rgb{0.0f};
  *cos_i = wi_local.z;
  return tinted(world, x, world.brdfs().f_and_pdf(x.material, wi_local, wo_local, pdf_w));
}

float brdf_pdf_w(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  if (!same_side(x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return 0.0f;
  // Brdfs::pdf(mat, given, sampled): the viewer direction is the given one (see sample_brdf).
  return world.brdfs().pdf(x.material, wo_local, wi_local);
}

}  // namespace metrolux
