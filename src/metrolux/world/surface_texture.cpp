#include "metrolux/world/surface_texture.h"

#include "metrolux/util/capacity_bytes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace metrolux {

namespace {
Rgb inverse_mean(Rgb mean) {
  Rgb inv;
  for (int c = 0; c < 3; ++c) inv[c] = mean[c] > 0 ? 1.0f / mean[c] : 0.0f;
  return inv;
}
// A number in [0, 1) from a point (the stochastic cutoff of AlphaMode::blend): the same point
// always gets the same number, so every ray agrees on which points are there.
float point_hash(uint32_t prim, float b1, float b2) {
  uint32_t u1, u2;
  std::memcpy(&u1, &b1, 4);
  std::memcpy(&u2, &b2, 4);
  uint64_t h = (uint64_t(prim) << 32 | u1) * 0x9E3779B97F4A7C15ull ^ (uint64_t(u2) * 0xC2B2AE3D27D4EB4Full);
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return float(h >> 40) * 0x1p-24f;
}
}  // namespace

void SurfaceTextures::build(const Scene& scene) {
  scene_ = &scene;
  materials_.assign(scene.materials.size(), MaterialTextures{});
  any_cut_out_ = false;
  bool any_textured = false, any_emission_textured = false;
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    MaterialTextures& mt = materials_[i];
    auto texture = [&](const TextureRef& ref) -> const Texture* {
      return ref.valid() && size_t(ref.id) < scene.textures.size() ? &scene.textures[ref.id] : nullptr;
    };
    mt.kd = texture(m.kd_map);
    mt.ks = texture(m.ks_map);
    mt.kd_ref = &m.kd_map;
    mt.ks_ref = &m.ks_map;
    if (mt.kd) mt.kd_inv_mean = inverse_mean(mt.kd->mean().rgb);
    if (mt.ks) mt.ks_inv_mean = inverse_mean(mt.ks->mean().rgb);
    if (m.is_cut_out()) {
      mt.alpha = texture(m.alpha_map);
      mt.alpha_ref = &m.alpha_map;
      any_cut_out_ = true;
    }
    if (m.is_emissive()) {
      mt.Le = texture(m.Le_map);
      mt.Le_ref = &m.Le_map;
      if (mt.Le) mt.Le_inv_mean = inverse_mean(mt.Le->mean().rgb);
    }
    any_textured = any_textured || mt.textured();
    any_emission_textured = any_emission_textured || mt.Le;
  }
  build_patch_tints(any_textured, any_emission_textured);
}

void SurfaceTextures::build_patch_tints(bool albedo, bool emission) {
  const TriangleMesh& mesh = scene_->mesh;
  patch_tint_.clear();
  patch_emission_tint_.clear();
  if (albedo) patch_tint_.assign(mesh.triangle_count(), AlbedoTint{});
  if (emission) patch_emission_tint_.assign(mesh.triangle_count(), Rgb{1.0f});
  if (!albedo && !emission) return;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangle_count(), 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t p = r.begin(); p < r.end(); ++p) {
                        const uint32_t mat = mesh.material_ids[p];
                        const MaterialTextures& mt = materials_[mat];
                        const uint32_t patch = uint32_t(p);
                        if (albedo && mt.textured()) {
                          const Rgb kd = mt.kd ? triangle_mean(patch, *mt.kd, *mt.kd_ref) : Rgb{0.0f};
                          const Rgb ks = mt.ks ? triangle_mean(patch, *mt.ks, *mt.ks_ref) : Rgb{0.0f};
                          patch_tint_[p] = tint_of(scene_->materials[mat], mt, kd, ks);
                        }
                        if (emission && mt.Le)
                          patch_emission_tint_[p] = triangle_mean(patch, *mt.Le, *mt.Le_ref) * mt.Le_inv_mean;
                      }
                    });
}

Vec2 SurfaceTextures::uv(uint32_t patch, float b1, float b2) const {
  const TriangleMesh& mesh = scene_->mesh;
  if (!mesh.has_uvs()) return {};
  const auto& tri = mesh.triangles[patch];
  return mesh.uvs[tri[0]] * (1 - b1 - b2) + mesh.uvs[tri[1]] * b1 + mesh.uvs[tri[2]] * b2;
}

Rgb SurfaceTextures::texel(uint32_t patch, float b1, float b2, float distance, const Texture& t,
                           const TextureRef& ref) const {
  const float width = std::max(0.0f, distance) * spread_;  // the footprint's side in world units
  const float texels = width * texels_per_length(patch, t, ref);
  return t.sample(ref.transform.apply(uv(patch, b1, b2)), Texture::lod_of_footprint(texels), ref.wrap_u, ref.wrap_v)
      .rgb;
}

Rgb SurfaceTextures::triangle_mean(uint32_t patch, const Texture& t, const TextureRef& ref) const {
  const TriangleMesh& mesh = scene_->mesh;
  if (!mesh.has_uvs()) return texel(patch, 0, 0, 0, t, ref);  // every point at (0, 0): the texel there
  const auto& tri = mesh.triangles[patch];
  const UvTransform& xf = ref.transform;
  return t
      .triangle_mean(xf.apply(mesh.uvs[tri[0]]), xf.apply(mesh.uvs[tri[1]]), xf.apply(mesh.uvs[tri[2]]), ref.wrap_u,
                     ref.wrap_v)
      .rgb;
}

float SurfaceTextures::texels_per_length(uint32_t patch, const Texture& t, const TextureRef& ref) const {
  const TriangleMesh& mesh = scene_->mesh;
  if (!mesh.has_uvs()) return 0;
  const auto& tri = mesh.triangles[patch];
  const Vec2 a = mesh.uvs[tri[0]], e1 = mesh.uvs[tri[1]] - a, e2 = mesh.uvs[tri[2]] - a;
  const float uv_area = 0.5f * std::abs(e1.x * e2.y - e1.y * e2.x) * ref.transform.area_scale();
  const float area = 0.5f * length(mesh.cross_normal(patch));
  const float density = uv_area * float(t.width()) * float(t.height()) / area;  // texels per unit area
  return std::isfinite(density) && density > 0 ? std::sqrt(density) : 0.0f;
}

AlbedoTint SurfaceTextures::tint_of(const Material& m, const MaterialTextures& mt, Rgb kd_texel, Rgb ks_texel) const {
  AlbedoTint t;
  if (mt.kd) t.kd = kd_texel * mt.kd_inv_mean;
  if (mt.ks) t.ks = ks_texel * mt.ks_inv_mean;
  for (int c = 0; c < 3; ++c) {  // kd t_kd + ks t_ks <= 1: the texel's own energy check
    const float s = m.ks[c] * t.ks[c];
    if (s > 1) t.ks[c] = 1 / m.ks[c];
    const float d = m.kd[c] * t.kd[c];
    const float room = std::max(0.0f, 1 - m.ks[c] * t.ks[c]);
    if (d > room) t.kd[c] = room / m.kd[c];
  }
  return t;
}

AlbedoTint SurfaceTextures::at(uint32_t patch, float b1, float b2, float distance) const {
  if (patch_tint_.empty()) return {};
  const uint32_t mat = scene_->mesh.material_ids[patch];
  const MaterialTextures& mt = materials_[mat];
  if (!mt.textured()) return {};
  return tint_of(scene_->materials[mat], mt, mt.kd ? texel(patch, b1, b2, distance, *mt.kd, *mt.kd_ref) : Rgb{0.0f},
                 mt.ks ? texel(patch, b1, b2, distance, *mt.ks, *mt.ks_ref) : Rgb{0.0f});
}

Rgb SurfaceTextures::emission_tint(uint32_t patch, float b1, float b2) const {
  if (patch_emission_tint_.empty()) return Rgb{1.0f};
  const MaterialTextures& mt = materials_[scene_->mesh.material_ids[patch]];
  if (!mt.Le) return Rgb{1.0f};
  return texel(patch, b1, b2, 0.0f, *mt.Le, *mt.Le_ref) * mt.Le_inv_mean;
}

Rgb SurfaceTextures::albedo_ratio(uint32_t patch, float b1, float b2, float distance) const {
  if (patch_tint_.empty()) return Rgb{1.0f};
  const uint32_t mat = scene_->mesh.material_ids[patch];
  if (!materials_[mat].textured()) return Rgb{1.0f};
  const Material& m = scene_->materials[mat];
  const AlbedoTint here = at(patch, b1, b2, distance), mean = patch_tint_[patch];
  Rgb ratio{1.0f};
  for (int c = 0; c < 3; ++c) {
    const float rho_patch = m.kd[c] * mean.kd[c] + m.ks[c] * mean.ks[c];
    if (rho_patch > 0) ratio[c] = (m.kd[c] * here.kd[c] + m.ks[c] * here.ks[c]) / rho_patch;
  }
  return ratio;
}

bool SurfaceTextures::cut_out(uint32_t prim) const {
  return any_cut_out_ && scene_->materials[scene_->mesh.material_ids[prim]].is_cut_out();
}

float SurfaceTextures::coverage(uint32_t prim, float b1, float b2) const {
  const uint32_t mat = scene_->mesh.material_ids[prim];
  const Material& m = scene_->materials[mat];
  if (!m.is_cut_out()) return 1.0f;
  const MaterialTextures& mt = materials_[mat];
  float a = m.alpha;
  if (mt.alpha) {
    const Rgba v = mt.alpha->sample(mt.alpha_ref->transform.apply(uv(prim, b1, b2)), 0.0f, mt.alpha_ref->wrap_u,
                                    mt.alpha_ref->wrap_v);
    a *= mt.alpha->has_alpha() ? v.a : v.rgb.r;
  }
  return a;
}

bool SurfaceTextures::keeps(uint32_t prim, float b1, float b2) const {
  const Material& m = scene_->materials[scene_->mesh.material_ids[prim]];
  const float a = coverage(prim, b1, b2);
  if (m.alpha_mode == AlphaMode::blend) return a > point_hash(prim, b1, b2);
  return a >= m.alpha_cutoff;
}

size_t SurfaceTextures::memory_bytes() const {
  return capacity_bytes(patch_tint_) + capacity_bytes(patch_emission_tint_) + capacity_bytes(materials_);
}

}  // namespace metrolux
