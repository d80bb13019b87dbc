#include "metrolux/render/surface_point.h"

#include "metrolux/geometry/barycentric.h"
#include "metrolux/solver/thin_sheets.h"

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
// wi (world and local) is on x's side in both hemispheres, or on the other side in both for a
// material that transmits.
inline bool consistent_side(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wi_local) {
  const bool above = dot(wi_world, x.ng) > 0;
  if (above != (wi_local.z > 0) || wi_local.z == 0) return false;
  return above || world.brdfs().transmits(x.material);
}
}  // namespace

bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, Rng& rng, BrdfSampleWorld& out) {
  // Draw the three numbers unconditionally so that the stream position does not depend on
  // which branch is taken (keeps paths comparable between runs and strategies).
  const float u_select = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
  return sample_brdf(world, x, wo_world, u_select, u1, u2, out);
}

bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, float u_select, float u1, float u2,
                 BrdfSampleWorld& out) {
  const Vec3 wo_local = x.shading.to_local(wo_world);
  if (!same_side(x, wo_world, wo_local)) return false;
  BsdfSample s;
  if (!world.brdfs().sample_bsdf(x.material, x.front, wo_local, u_select, u1, u2, s, x.tint)) return false;
  if (s.wi.z == 0 || !(s.pdf_w > 0) || !std::isfinite(s.pdf_w)) return false;
  const Vec3 wi_world = normalize(x.shading.to_world(s.wi));
  if (!is_finite(wi_world) || !consistent_side(world, x, wi_world, s.wi)) return false;
  out.wi_world = wi_world;
  out.f = s.f;
  out.pdf_w = s.pdf_w;
  out.cos_i = std::abs(s.wi.z);
  out.delta = s.delta;
  out.transmitted = s.wi.z < 0;
  return true;
}

bool solution_carries(const World& world, const SurfacePoint& x, const BrdfSampleWorld& s) {
  return !s.transmitted || passes_solver_rays(world, x.patch);
}

Rgb eval_brdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  if (cos_i) *cos_i = 0;
  if (!consistent_side(world, x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return Rgb{0.0f};
  if (cos_i) *cos_i = std::abs(wi_local.z);
  return world.brdfs().eval(x.material, x.front, wo_local, wi_local, x.tint);
}

Rgb eval_brdf_pdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i, float* pdf_w) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  *cos_i = 0;
  *pdf_w = 0;
  if (!consistent_side(world, x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return Rgb{0.0f};
  *cos_i = std::abs(wi_local.z);
  return world.brdfs().eval_density(x.material, x.front, wo_local, wi_local, pdf_w, x.tint);
}

float brdf_pdf_w(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world) {
  const Vec3 wi_local = x.shading.to_local(wi_world), wo_local = x.shading.to_local(wo_world);
  if (!consistent_side(world, x, wi_world, wi_local) || !same_side(x, wo_world, wo_local)) return 0.0f;
  // The viewer direction is the given one (see sample_brdf).
  return world.brdfs().density(x.material, x.front, wo_local, wi_local, x.tint);
}

}  // namespace metrolux
