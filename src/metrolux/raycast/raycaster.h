#pragma once
// Ray casting behind a small interface (Embree 3 in embree_caster.cpp; a brute-force caster for
// tests). Rays must be finite: Debian's Embree asserts on NaN, so callers never send one and the
// Embree backend checks in debug builds.
#include "metrolux/geometry/mesh.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <span>

namespace metrolux {

struct Ray {
  Vec3 org, dir;  // dir need not be unit; t is in units of |dir|
  float tnear = 0.0f;
  float tfar = std::numeric_limits<float>::infinity();
  // A triangle the ray ignores (UINT32_MAX: none): the one its origin lies on, for a ray that
  // leaves a surface point itself instead of an offset_origin (docs/DESIGN.md §6.5: the
  // solver's transfers, whose visibility must be the same from either end).
  uint32_t skip = UINT32_MAX;
};

// How the rays of one intersect_many relate: incoherent (the solver's transfers, gather rays:
// any directions) or coherent (neighbouring camera rays from one eye: Embree may then trace
// them as packets).
enum class RayCoherence { incoherent, coherent };

struct Hit {
  uint32_t prim = UINT32_MAX;  // triangle (= patch) id
  float t = 0;                 // ray parameter of the hit
  float b1 = 0, b2 = 0;        // barycentrics of vertices 1 and 2 (vertex 0 gets 1 - b1 - b2)
  bool front = true;           // true if the ray arrived on the side the winding normal faces
  bool valid() const { return prim != UINT32_MAX; }
};

class RayCaster {
 public:
  virtual ~RayCaster() = default;
  // Closest hit in (tnear, tfar) on any triangle but ray.skip; false (and hit untouched) if none.
  virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
  // hits[i] = the closest hit of rays[i], as intersect gives it (prim = UINT32_MAX for none);
  // rays.size() == hits.size(). Independent rays cast together (the solver's batches) overlap
  // their memory traffic. `coherence` is a hint only: the hits are the same either way. The
  // default calls intersect for each.
  virtual void intersect_many(std::span<const Ray> rays, std::span<Hit> hits,
                              RayCoherence coherence = RayCoherence::incoherent) const;
  // True if anything but ray.skip lies in (tnear, tfar).
  virtual bool occluded(const Ray& ray) const = 0;
  // blocked[i] = occluded(rays[i]) (1 or 0); rays.size() == blocked.size() (may be 0). Shadow
  // rays of many points cast together (the image pass's waves). The default calls occluded for
  // each.
  virtual void occluded_many(std::span<const Ray> rays, std::span<uint8_t> blocked) const;
  // Bytes the caster holds beyond the mesh (its acceleration structure and any copies).
  virtual size_t memory_bytes() const { return 0; }
};

// hits[i] = the closest hit of rays[i], incoherent rays: one ray alone through intersect (a
// stream of one costs more than the single query), more in one intersect_many.
inline void intersect_incoherent(const RayCaster& caster, std::span<const Ray> rays, std::span<Hit> hits) {
  if (rays.size() == 1) {
    hits[0] = Hit{};
    caster.intersect(rays[0], hits[0]);
  } else {
    caster.intersect_many(rays, hits);
  }
}

// Which hits count on triangles that are partly cut out (alpha masks, docs/DESIGN.md §2.8): the
// caster asks keeps() for every candidate hit on a triangle with cut_out(prim), and a hit it
// rejects is passed through by every query (closest hit and occlusion alike).
class HitFilter {
 public:
  virtual ~HitFilter() = default;
  virtual bool cut_out(uint32_t prim) const = 0;
  // True if the point at barycentrics (b1, b2) of prim is solid. Deterministic in its arguments.
  virtual bool keeps(uint32_t prim, float b1, float b2) const = 0;
};

// Builds an Embree 3 BVH over the mesh (one device for the whole process, its errors routed
// to the log as metrolux::Error). The mesh must outlive the caster and stay unchanged; if its
// vertex array was padded by pad_for_ray_caster, Embree uses the mesh's arrays instead of copies.
// With a filter (which must outlive the caster), hits it rejects are ignored through Embree's
// filter functions.
std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh, const HitFilter* filter = nullptr);
// Reserves room for one more vertex (without adding one) so that make_embree_caster can share
// the vertex array: Embree reads 4 bytes past the last vertex.
void pad_for_ray_caster(TriangleMesh& mesh);
// O(N) per ray, for tests only.
std::unique_ptr<RayCaster> make_brute_force_caster(const TriangleMesh& mesh);

// Self-intersection: a ray leaving a surface point p with geometric unit normal ng starts at
// offset_origin(p, ng, toward) — p pushed along ±ng (the side `toward` points to) by an amount
// that scales with |p| and with the scene size (scene_scale = bounding-box diagonal).
Vec3 offset_origin(Vec3 p, Vec3 ng, Vec3 toward, float scene_scale);
// The other convention, for rays whose visibility must be the same from either end (the solver's
// transfers, docs/DESIGN.md §6.5): the ray starts at the surface point p itself, skips its own
// triangle (Ray::skip) and starts at tnear = surface_tnear(p), offset_origin's ulps term only
// (a ray direction is unit): it clears the origin's own rounding, so that the skipped triangle
// is rarely met, and passes over other surfaces only within that distance of either end.
float surface_tnear(Vec3 p);

}  // namespace metrolux
