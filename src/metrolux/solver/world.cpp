#include "metrolux/solver/world.h"

namespace metrolux {

World::World(Scene scene, const WorldOptions& options) : scene_(std::move(scene)) {
  duplicates_dropped_ = drop_duplicate_triangles(scene_.mesh);
  tess_stats_ = tessellate(scene_.mesh, options.tessellation);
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

Vec3 World::shading_normal(size_t patch, float b1, float b2) const {
  const Vec3 ng = patches_[patch].normal;
  const auto& mesh = scene_.mesh;
  if (!mesh.has_normals()) return ng;
  const auto& t = mesh.triangles[patch];
  Vec3 n = mesh.normals[t[0]] * (1 - b1 - b2) + mesh.normals[t[1]] * b1 + mesh.normals[t[2]] * b2;
  float len = length(n);
  if (!(len > 0) || !std::isfinite(len)) return ng;
  n = n / len;
  return dot(n, ng) < 0 ? -n : n;
}

}  // namespace metrolux
