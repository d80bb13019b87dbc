#pragma once
// A scene ready to be solved and rendered: coincident duplicate triangles dropped, tessellated
// into patches (each triangle a patch, Morton-ordered), with its ray caster, BRDF tables and per-patch geometry. Built once; shared
// read-only by the solver, the image pass and the path tracer.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/material/brdf.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/scene/scene.h"
#include "metrolux/solver/open_area.h"

#include <memory>
#include <vector>

namespace metrolux {

struct PatchGeometry {
  Vec3 p0, e1, e2;   // vertex 0 and the edges to vertices 1 and 2
  Vec3 normal;       // unit geometric normal (p1-p0)x(p2-p0), the "front" side
  float area = 0;
  Vec3 point(float b1, float b2) const { return p0 + e1 * b1 + e2 * b2; }
};

// Patch side index: 2 * patch + (front ? 0 : 1).
inline size_t side_index(size_t patch, bool front) { return 2 * patch + (front ? 0 : 1); }

struct WorldOptions {
  TessellationOptions tessellation;  // default: no subdivision, Morton order
  OpenAreaOptions contacts;          // buried regions at contacts (solver/open_area.h)
};

class World {
 public:
  // Takes the scene, tessellates it as asked, builds the caster (Embree) and tables.
  World(Scene scene, const WorldOptions& options = {});

  const Scene& scene() const { return scene_; }
  const TriangleMesh& mesh() const { return scene_.mesh; }
  const RayCaster& caster() const { return *caster_; }
  const Brdfs& brdfs() const { return *brdfs_; }
  const PatchGeometry& patch(size_t i) const { return patches_[i]; }
  size_t patch_count() const { return patches_.size(); }
  uint32_t material_id(size_t patch) const { return scene_.mesh.material_ids[patch]; }
  const Material& material(size_t patch) const { return scene_.material_of(patch); }
  float scene_scale() const { return scene_scale_; }  // bounding-box diagonal
  const TessellationStats& tessellation() const { return tess_stats_; }
  // Coincident duplicate triangles dropped before tessellation (drop_duplicate_triangles).
  size_t duplicates_dropped() const { return duplicates_dropped_; }
  // Open and buried parts of every patch side (all open if options.contacts.enabled is false).
  const OpenArea& open_area() const { return open_area_; }
  // Area of side s's open part: its patch's area times open_area().fraction(s).
  float open_area_of(size_t side) const { return patches_[side / 2].area * open_area_.fraction(side); }
  // open_area_of of every patch's front (or back) side, one value per patch.
  std::vector<float> open_areas(bool front) const;

  // Shading normal at barycentrics (b1, b2) of a patch: interpolated vertex normals if the mesh
  // has them (flipped to the geometric normal's hemisphere), else the geometric normal. Unit.
  Vec3 shading_normal(size_t patch, float b1, float b2) const;

 private:
  Scene scene_;
  TessellationStats tess_stats_;
  std::unique_ptr<RayCaster> caster_;
  std::unique_ptr<Brdfs> brdfs_;
  std::vector<PatchGeometry> patches_;
  OpenArea open_area_;
  size_t duplicates_dropped_ = 0;
  float scene_scale_ = 1;
};

}  // namespace metrolux
