#pragma once
// A scene ready to be solved and rendered: coincident duplicate triangles dropped, tessellated
// into patches (each triangle a patch, Morton-ordered), with its ray caster, BRDF tables and per-patch geometry. Built
// once; shared read-only by the solver, the image pass and the path tracer.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/material/brdf.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/scene/scene.h"
#include "metrolux/world/open_area.h"
#include "metrolux/world/sky_portals.h"
#include "metrolux/world/surface_texture.h"

#include <array>
#include <memory>
#include <vector>

namespace metrolux {

// A patch's geometry, assembled on demand (World::patch) from the mesh's shared vertices and the
// patch's stored normal and area, so that no vertex is stored twice.
struct PatchGeometry {
  Vec3 p0, e1, e2;  // vertex 0 and the edges to vertices 1 and 2
  Vec3 normal;      // unit geometric normal (p1-p0)x(p2-p0), the "front" side
  float area = 0;
  Vec3 point(float b1, float b2) const { return p0 + e1 * b1 + e2 * b2; }
};

// What World stores per patch besides the mesh: 16 bytes.
struct PatchFrame {
  Vec3 normal;  // as PatchGeometry::normal
  float area = 0;
};

// Patch side index: 2 * patch + (front ? 0 : 1).
inline size_t side_index(size_t patch, bool front) { return 2 * patch + (front ? 0 : 1); }

struct WorldOptions {
  TessellationOptions tessellation;  // default: no subdivision, Morton order
  OpenAreaOptions contacts;          // buried regions at contacts (world/open_area.h)
};

// The world/ layer sits on scene/ and raycast/, below both solver/ and render/ (docs/DESIGN.md
// §1, §2.1). A World is neither copyable nor movable: its Embree caster refers to the World's
// own mesh, and RadianceState, BasicMethod, ImagePass and PathTracer keep pointers to the World
// itself, so a moved-from or copied World would leave them dangling. Construct it where it
// lives; a function may still return one by value (`return World(scene, options);` is
// guaranteed copy elision), or hold it in a std::unique_ptr.
class World {
 public:
  // Takes the scene, adds its sky enclosure if it has a sky (scene/lights.h; around the scene's
  // bounds only: callers that know the camera add it first), tessellates it as asked (never
  // splitting Scene::unsplit_materials), builds the caster (Embree) and tables.
  World(Scene scene, const WorldOptions& options = {});
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  World(World&&) = delete;
  World& operator=(World&&) = delete;

  const Scene& scene() const { return scene_; }
  const TriangleMesh& mesh() const { return scene_.mesh; }
  const RayCaster& caster() const { return *caster_; }
  const Brdfs& brdfs() const { return *brdfs_; }
  // The textures on the patches (kd/ks tints at a point and per patch) and the alpha masks the
  // caster honours (world/surface_texture.h).
  const SurfaceTextures& textures() const { return textures_; }
  // The pixel spread (radians) the texture lookups' mip level assumes (the camera's field of
  // view over its height; SurfaceTextures::kDefaultSpread until set).
  void set_texture_spread(float radians) { textures_.set_spread(radians); }
  // Patch i's vertex 0, edges and frame (the edges computed from the mesh's vertices: the same
  // bits every time).
  PatchGeometry patch(size_t i) const {
    const auto& tri = scene_.mesh.triangles[i];
    const Vec3 p0 = scene_.mesh.positions[tri[0]];
    const PatchFrame& f = frames_[i];
    return {p0, scene_.mesh.positions[tri[1]] - p0, scene_.mesh.positions[tri[2]] - p0, f.normal, f.area};
  }
  const Vec3& patch_normal(size_t i) const { return frames_[i].normal; }
  float patch_area(size_t i) const { return frames_[i].area; }
  size_t patch_count() const { return frames_.size(); }
  uint32_t material_id(size_t patch) const { return scene_.mesh.material_ids[patch]; }
  const Material& material(size_t patch) const { return scene_.material_of(patch); }
  float scene_scale() const { return scene_scale_; }  // bounding-box diagonal

  // The sky (docs/DESIGN.md §2.6): the environment its enclosure emits (nullptr without a sky),
  // whether a patch is one of the enclosure's, and how far a ray from p (inside
  // Scene::sky_clear_radius of Scene::sky_center) along unit d travels to that sphere's surface
  // (a shadow ray toward the sky ends there: beyond lies only the enclosure).
  const Environment* environment() const { return scene_.environment.get(); }
  bool is_sky(size_t patch) const { return material_id(patch) == scene_.sky_material; }
  float sky_distance(Vec3 p, Vec3 d) const;
  // The radiance side (patch, front) emits as the solver weighs its power (RadianceState::
  // emitted): its material's Le, or for a patch of the sky enclosure the cosine-weighted mean of
  // the environment over the directions it emits into, (1/pi) int L(-w) cos dw, so that the
  // enclosure's patches shoot in proportion to the power each sends into the scene.
  // Plus, where the scene has point or spot lights, the radiance the side reflects of their
  // direct light (point_direct: the solver shoots it on as emission, docs/DESIGN.md §2.7).
  Rgb emission(size_t patch, bool front) const {
    const Rgb own = own_emission(patch, front);
    return point_direct_.empty() ? own : own + point_direct_[side_index(patch, front)];
  }
  // The part of emission() that the side emits itself (material Le times its emission
  // texture's mean over the patch, SurfaceTextures::patch_emission_tint; the sky's), without the
  // lamps' light it reflects: what the solver's transfers carry as emitted (the rest as
  // reflected, so that it counts as indirect light where it lands, docs/DESIGN.md §2.7).
  Rgb own_emission(size_t patch, bool front) const {
    const Material& m = material(patch);
    if (!m.emits_from(front)) return Rgb{0.0f};
    return is_sky(patch) ? sky_emission(patch) : m.Le * textures_.patch_emission_tint(uint32_t(patch));
  }
  // The point and spot lights (scene/point_light.h).
  const std::vector<PointLight>& point_lights() const { return scene_.point_lights; }
  // The diffuse radiance side s reflects of the point and spot lights' direct light: rho/pi
  // times the mean irradiance over 4 x 4 to 32 x 32 stratified points of its open part (more
  // where the patch is large against the light's footprint, world.cpp), each with a shadow ray
  // (0 for every side without point lights).
  Rgb point_direct(size_t side) const { return point_direct_.empty() ? Rgb{0.0f} : point_direct_[side]; }
  // With which probability a sky patch's shooting direction comes from the environment's own
  // distribution instead of the cosine (0 for a uniform sky: its cosine shooting is exact).
  float sky_shoot_environment_probability() const { return sky_environment_share_; }
  // The sky's portals (docs/DESIGN.md §2.9; empty without a sky or portals), oriented: each
  // normal points to the side fewer of its probe rays escape from.
  const SkyPortals& portals() const { return portals_; }
  // With which probability a sky patch's solver ray starts through a portal (1 - the scene's
  // portal_fallback; 0 without portals).
  float portal_share() const { return portal_share_; }
  // The factor on the sky patches' shooting weights (1 without portals): with portals, the
  // power entering through them over the enclosure's, plus the fallback share (the weights only
  // choose sources; the estimator divides by them).
  float sky_source_scale() const { return sky_source_scale_; }
  const TessellationStats& tessellation() const { return tess_stats_; }
  // Coincident duplicate triangles dropped before tessellation (drop_duplicate_triangles).
  size_t duplicates_dropped() const { return duplicates_dropped_; }
  // Open and buried parts of every patch side (all open if options.contacts.enabled is false).
  const OpenArea& open_area() const { return open_area_; }
  // Area of side s's open part: its patch's area times open_area().fraction(s).
  float open_area_of(size_t side) const { return frames_[side / 2].area * open_area_.fraction(side); }
  // open_area_of of every patch's front (or back) side, one value per patch.
  std::vector<float> open_areas(bool front) const;

  // Shading normal at barycentrics (b1, b2) of a patch: the corner normals interpolated (flipped
  // to the geometric normal's hemisphere; the geometric normal if they cancel). Unit. A corner's
  // normal is the mesh's vertex normal (OBJ vn, PLY normals, glTF NORMAL) where it has a valid
  // one, else the area-weighted mean of the geometric normals of the triangles that share the
  // corner's smooth vertex (geometry/smooth_vertices.h: same material, creases below
  // kDefaultCreaseAngleDeg), so smooth objects without normals shade smoothly and the edges of
  // boxes stay sharp.
  // Corner normals are stored only where needed: for every patch of a mesh that gives normals,
  // else (all smoothed) for the patches whose corners are not all within kFlatCornerCos of the
  // geometric normal; the others shade with the geometric normal itself.
  Vec3 shading_normal(size_t patch, float b1, float b2) const;
  static constexpr float kFlatCornerCos = 1 - 1e-6f;  // about 0.08 degrees

  // Bytes of what World stores per patch (frames) and of the stored corner normals; the memory
  // figure of a run sums these with the mesh, open area, caster and solver
  // (world/memory_footprint.h).
  size_t frame_bytes() const;
  size_t shading_normal_bytes() const;

 private:
  void build_corner_normals();
  void build_sky_emission();
  void build_point_direct();
  void build_portals();
  // Which side of portal k is the interior: the one fewer cosine probe rays escape to the sky from.
  Vec3 inward_normal(const Portal& portal) const;
  SkyPortals portals_;
  float portal_share_ = 0, sky_source_scale_ = 1;
  std::vector<Rgb> point_direct_;  // per side index, empty without point lights
  Rgb sky_emission(size_t patch) const;
  std::vector<std::pair<uint32_t, Rgb>> sky_emission_;  // (patch, radiance), by patch
  float sky_environment_share_ = 0;
  Scene scene_;
  SurfaceTextures textures_;  // before caster_: its alpha filter
  TessellationStats tess_stats_;
  std::unique_ptr<RayCaster> caster_;
  std::unique_ptr<Brdfs> brdfs_;
  std::vector<PatchFrame> frames_;
  OpenArea open_area_;
  size_t duplicates_dropped_ = 0;
  // Bit p of smooth_bits_ is set if patch p stores corner normals (none set: both empty); its
  // normals are corner_normals_[rank], rank = smooth_rank_[p / 64] + set bits below p in its
  // word. A bit and a rank per patch instead of an index: 0.19 bytes a patch.
  std::vector<uint64_t> smooth_bits_;
  std::vector<uint32_t> smooth_rank_;
  std::vector<std::array<Vec3, 3>> corner_normals_;
  float scene_scale_ = 1;
};

}  // namespace metrolux
