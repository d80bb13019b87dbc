#pragma once
// A point on a patch side as seen from one side, with the frames the BRDF needs, and the small
// helpers every estimator of the render layer shares (emission, BRDF sampling in world space,
// spawning rays). Conventions (world/world.h): Hit.front = the ray arrived on the winding-normal
// side; both sides reflect with the patch's material; emission leaves the front only unless
// material.two_sided_emission.
#include "metrolux/math/frame.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/world/world.h"
#include "metrolux/util/rng.h"

#include <cstdint>

namespace metrolux {

struct SurfacePoint {
  uint32_t patch = 0;
  float b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2 (after inset_barycentrics)
  bool front = true;     // the side the viewer (and so any reflected light) is on
  uint32_t material = 0;
  Vec3 position;
  Vec3 ng;        // unit geometric normal of that side
  Frame shading;  // around the shading normal of that side (local z)
  // The material's kd and ks multipliers at this point (its textures' texels; 1 untextured):
  // every BRDF evaluation and sample below uses kd ⊙ tint.kd and ks ⊙ tint.ks.
  AlbedoTint tint;
};

// Where a ray landed, before any frame is built: the patch side and the inset barycentrics
// (what a lookup of the patch solution needs; SurfacePoint's first fields).
struct SurfaceHit {
  uint32_t patch = 0;
  float b1 = 0, b2 = 0;  // after inset_barycentrics
  bool front = true;
  float distance = 0;  // the ray's length to it (the texture lookup's footprint), 0 if none
};
// The side and point a ray hit (side = hit.front), barycentrics inset as make_surface_point's.
SurfaceHit surface_hit(const Hit& hit);
// The same for a ray that left a surface (a gather ray, a path's next segment): its texture
// lookups assume a cone kIndirectConeScale times wider than a camera pixel's (distance scaled by
// it), so they read coarser mip levels: such a ray stands for a whole lobe of directions, and the
// coarse levels stay in cache (the full-resolution lookups there cost the image pass a third).
inline constexpr float kIndirectConeScale = 16.0f;
SurfaceHit surface_hit_indirect(const Hit& hit);

// The point at barycentrics (b1, b2) of `patch`, seen from side `front`. Barycentrics within
// 1e-4 of an edge are moved onto that distance first (geometry/barycentric.h
// inset_barycentrics) so that rays spawned there cannot slip into a neighbouring patch's plane.
SurfacePoint make_surface_point(const World& world, uint32_t patch, float b1, float b2, bool front);
// The point of a SurfaceHit (the same as make_surface_point of the hit it came from).
SurfacePoint make_surface_point(const World& world, const SurfaceHit& y);
// The point a ray hit (side = hit.front).
inline SurfacePoint make_surface_point(const World& world, const Hit& hit) {
  return make_surface_point(world, surface_hit(hit));
}

// Radiance emitted at barycentrics (b1, b2) of side (patch, front) toward a viewer whose ray met
// it travelling along `dir` (any length > 0): the environment's radiance(dir / |dir|) on the sky
// enclosure (docs/DESIGN.md §2.6), else material Le times its emission texture's tint at the
// point (world/surface_texture.h emission_tint) if it emits from that side, else 0.
inline Rgb emitted_radiance(const World& world, uint32_t patch, bool front, float b1, float b2, Vec3 dir) {
  const Material& m = world.material(patch);
  if (!m.emits_from(front)) return Rgb{0.0f};
  if (world.is_sky(patch)) return world.environment()->radiance(normalize(dir));
  return world.textures().emission_textured() ? m.Le * world.textures().emission_tint(patch, b1, b2) : m.Le;
}
// The same where a ray met a surface.
inline Rgb emitted_radiance(const World& world, const Hit& hit, Vec3 dir) {
  return emitted_radiance(world, hit.prim, hit.front, hit.b1, hit.b2, dir);
}

// A ray leaving x along unit direction dir_world (offset against self-intersection).
inline Ray spawn_ray(const World& world, const SurfacePoint& x, Vec3 dir_world) {
  Ray r;
  r.org = offset_origin(x.position, x.ng, dir_world, world.scene_scale());
  r.dir = dir_world;
  return r;
}

// A sample of the incoming-light direction from x's exact material (material/bsdf.h) for the
// viewer direction wo.
struct BrdfSampleWorld {
  Vec3 wi_world;             // unit, toward the light: on x's side (reflection) or, for a material
                             // that transmits, on the other side (transmission), geometrically and
                             // in shading alike
  Rgb f;                     // f(wo, wi); for a delta lobe, f |wi.n| / pdf_w is the sample's weight
  float pdf_w = 0;           // solid-angle density of wi (Brdfs::density with wo given); for a delta
                             // lobe the probability of choosing it
  float cos_i = 0;           // |wi . shading normal| (> 0)
  bool delta = false;        // a delta lobe (mirror, smooth glass, thin sheet): no other technique
                             // can find this direction, so what it lands on takes MIS weight 1
  bool transmitted = false;  // wi is on the other side of x (the material transmitted)
};

// Whether the patch solution carries the light a sample `s` at x brings: everything but light
// transmitted by glass other than a thin sheet (solver/thin_sheets.h: sheets pass the solver's
// rays; glass volumes block them, docs/DESIGN.md §2.4). A path past such a transmission must
// not stop on the solution (render/path_tracer.h PathStop): the light behind the glass is
// missing from it.
bool solution_carries(const World& world, const SurfacePoint& x, const BrdfSampleWorld& s);

// Samples wi from the exact material at x given wo_world (unit, toward the viewer): the paper's
// modified Phong (symmetric, Brdfs::sample with the viewer's direction given) or any other model
// (Brdfs::sample_bsdf). Returns false if no direction was made, if wo lies below x's side, or if
// wi's geometric and shading sides disagree (or it is below x for a reflection).
bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, Rng& rng, BrdfSampleWorld& out);
// The same from given numbers in [0,1): u_select picks the lobe (diffuse or glossy), (u1, u2)
// the direction in it (stratified samples: the final gather, render/gather.h).
bool sample_brdf(const World& world, const SurfacePoint& x, Vec3 wo_world, float u_select, float u1, float u2,
                 BrdfSampleWorld& out);

// The non-delta part of f(wo, wi) at x for world directions (both unit, away from the surface);
// 0 unless wo is on x's side of the geometric and the shading hemisphere and wi is on one side of
// both (x's side, or the other for a material that transmits). cos_i receives |wi . shading normal|.
Rgb eval_brdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i = nullptr);
// Solid-angle density with which sample_brdf(x, wo) produces wi (0 where eval_brdf is 0).
float brdf_pdf_w(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world);
// eval_brdf and brdf_pdf_w together (the same values, one change of frame and one lobe
// evaluation: the emitter technique's f and its MIS weight's density).
Rgb eval_brdf_pdf(const World& world, const SurfacePoint& x, Vec3 wi_world, Vec3 wo_world, float* cos_i, float* pdf_w);

}  // namespace metrolux
