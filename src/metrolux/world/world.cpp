#include "metrolux/world/world.h"

#include "metrolux/geometry/smooth_vertices.h"
#include "metrolux/scene/lights.h"

#include <cmath>

namespace metrolux {

World::World(Scene scene, const WorldOptions& options) : scene_(std::move(scene)) {
  add_sky_enclosure(scene_);  // if the scene has a sky not yet made into geometry
  duplicates_dropped_ = drop_duplicate_triangles(scene_.mesh);
  TessellationOptions tessellation = options.tessellation;
  tessellation.unsplit_materials.insert(tessellation.unsplit_materials.end(), scene_.unsplit_materials.begin(),
                                        scene_.unsplit_materials.end());
  tess_stats_ = tessellate(scene_.mesh, tessellation);
  scene_scale_ = std::max(bounds_of(scene_.mesh).diagonal(), 1e-20f);
  const auto& mesh = scene_.mesh;
  patches_.resize(mesh.triangle_count());
  for (size_t i = 0; i < patches_.size(); ++i) {
    PatchGeometry& g = patches_[i];
    g.p0 = mesh.vertex(i, 0);
    g.e1 = mesh.vertex(i, 1) - g.p0;
    g.e2 = mesh.vertex(i, 2) - g.p0;
    Vec3 c = cross(g.e1, g.e2);
    float len = length(c);
    g.area = 0.5f * len;
    g.normal = len > 0 ? c / len : Vec3{0, 0, 1};
  }
  build_corner_normals();
  caster_ = make_embree_caster(scene_.mesh);
  brdfs_ = std::make_unique<Brdfs>(scene_.materials);
  std::vector<bool> emits(patches_.size());
  for (size_t i = 0; i < emits.size(); ++i) emits[i] = material(i).is_emissive();
  open_area_ = OpenArea(mesh, *caster_, emits, scene_scale_, options.contacts);
}

std::vector<float> World::open_areas(bool front) const {
  std::vector<float> out(patches_.size());
  for (size_t p = 0; p < out.size(); ++p) out[p] = open_area_of(side_index(p, front));
  return out;
}

namespace {
bool valid_normal(Vec3 n) {
  const float len = length(n);
  return std::isfinite(len) && len > 0.5f && len < 2.0f;
}
}  // namespace

void World::build_corner_normals() {
  const TriangleMesh& mesh = scene_.mesh;
  const size_t nt = mesh.triangle_count();
  corner_normals_.resize(nt);
  bool all_given = mesh.has_normals();
  for (size_t t = 0; t < nt && all_given; ++t)
    for (uint32_t v : mesh.triangles[t]) all_given = all_given && valid_normal(mesh.normals[v]);
  std::vector<Vec3> smooth_normal;
  SmoothVertices smooth;
  if (!all_given) {  // the smooth-vertex normals the missing ones are taken from
    smooth = build_smooth_vertices(mesh, kDefaultCreaseAngleDeg);
    smooth_normal.assign(smooth.vertex_count(), Vec3{});
    for (size_t t = 0; t < nt; ++t) {
      const Vec3 n = mesh.cross_normal(t);  // length 2A: area weighting
      if (!is_finite(n)) continue;
      for (uint32_t sv : smooth.corners[t]) smooth_normal[sv] += n;
    }
  }
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 ng = patches_[t].normal;
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = mesh.triangles[t][c];
      Vec3 n = mesh.has_normals() && valid_normal(mesh.normals[v]) ? mesh.normals[v]
                                                                     : smooth_normal[smooth.corners[t][c]];
      const float len = length(n);
      n = len > 0 && std::isfinite(len) ? n / len : ng;
      corner_normals_[t][c] = n;
    }
  }
}

Vec3 World::shading_normal(size_t patch, float b1, float b2) const {
  const Vec3 ng = patches_[patch].normal;
  const auto& c = corner_normals_[patch];
  Vec3 n = c[0] * (1 - b1 - b2) + c[1] * b1 + c[2] * b2;
  const float len = length(n);
  if (!(len > 1e-6f) || !std::isfinite(len)) return ng;
  n = n / len;
  return dot(n, ng) < 0 ? -n : n;
}

}  // namespace metrolux
