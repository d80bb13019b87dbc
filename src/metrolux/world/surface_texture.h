#pragma once
// Textures on the world's surfaces (docs/DESIGN.md §2.8): what a material's kd and ks are at a
// point of a patch (the texel at the point's texture coordinates, mip level from the ray's
// footprint), what they are over a whole patch (the texture integrated over the patch's UV
// triangle: the solver's reflectance), and which hits alpha masks cut out (the ray caster's
// HitFilter).
//
// Convention: a textured material's constants (Material::kd, ks) are its mean colour over the
// texture (what every untextured code path sees); at a point the parameter is
//     kd ⊙ tint.kd,  tint.kd = texel(kd_map) / mean(kd_map)   (per channel; 1 where untextured),
// and the same for ks. Tints are capped so that kd ⊙ tint.kd + ks ⊙ tint.ks <= 1 per channel
// (energy conservation per point, as enforce_energy_conservation does for the constants).
#include "metrolux/raycast/raycaster.h"
#include "metrolux/scene/scene.h"

#include <cstdint>
#include <vector>

namespace metrolux {

class SurfaceTextures final : public HitFilter {
 public:
  // The pixel's spread (radians) assumed until set_spread: a 40-degree field of view over
  // about 700 pixels.
  static constexpr float kDefaultSpread = 1e-3f;

  SurfaceTextures() = default;
  // Reads the scene's materials, textures and the mesh's UVs (the scene must outlive this and
  // stay unchanged: it is the World's own). Computes each textured patch's mean tint (in
  // parallel). A mesh without UVs has every point at UV (0, 0).
  void build(const Scene& scene);

  // True if some material has a kd or ks texture (otherwise every tint is 1).
  bool textured() const { return !patch_tint_.empty(); }
  // True if some material has an emission texture (Le_map; otherwise every emission tint is 1).
  bool emission_textured() const { return !patch_emission_tint_.empty(); }
  // True if some material is cut out by an alpha mask.
  bool any_cut_out() const { return any_cut_out_; }

  // The tint at barycentrics (b1, b2) of `patch` for a ray that travelled `distance` to it
  // (the mip level: a footprint of distance * spread in world units).
  AlbedoTint at(uint32_t patch, float b1, float b2, float distance) const;
  // The tint integrated over the patch (Texture::triangle_mean of its UV triangle, divided by
  // the mean): what the solver's patch reflects. 1 for untextured patches.
  AlbedoTint patch_tint(uint32_t patch) const { return patch_tint_.empty() ? AlbedoTint{} : patch_tint_[patch]; }
  // rho(point) / rho(patch) per channel with rho = kd ⊙ tint.kd + ks ⊙ tint.ks (the albedo at
  // normal incidence): the factor the final gather applies to the patch's reflected light at a
  // point (exact for a diffuse patch lit uniformly). 1 where untextured or rho(patch) is 0.
  Rgb albedo_ratio(uint32_t patch, float b1, float b2, float distance) const;

  // Emission at a point (docs/DESIGN.md §2.8): the multiplier of the material's Le at
  // barycentrics (b1, b2) of `patch`, texel(Le_map) / mean(Le_map) per channel (Le is the
  // texture's mean times its factor, as kd is); 1 for a material without an emission texture.
  // Read bilinearly at full resolution whatever the ray (as pbrt's area lights do), so the light
  // sampler and a ray that happens to meet the emitter see the same Le(point) and MIS combines
  // estimates of one function.
  Rgb emission_tint(uint32_t patch, float b1, float b2) const;
  // The same integrated over the patch (Texture::triangle_mean of its UV triangle, divided by
  // the mean): the patch's own emission in the solver and the light sampler's power. 1 for a
  // patch without an emission texture.
  Rgb patch_emission_tint(uint32_t patch) const {
    return patch_emission_tint_.empty() ? Rgb{1.0f} : patch_emission_tint_[patch];
  }

  void set_spread(float radians) { spread_ = radians > 0 && radians < 1 ? radians : kDefaultSpread; }
  float spread() const { return spread_; }

  // HitFilter: triangles of materials with an alpha mask; keeps() is true where the coverage
  // (alpha_map's alpha times Material::alpha) is >= alpha_cutoff (mask), or above a hash of the
  // point in [0, 1) (blend: a stochastic cutoff, deterministic in the point).
  bool cut_out(uint32_t prim) const override;
  bool keeps(uint32_t prim, float b1, float b2) const override;
  // The coverage at barycentrics (b1, b2) of prim (1 for a material without an alpha mask).
  float coverage(uint32_t prim, float b1, float b2) const;

  // Bytes of the per-patch tints (the textures themselves: Scene::textures.memory_bytes()).
  size_t memory_bytes() const;

 private:
  struct MaterialTextures {
    const Texture* kd = nullptr;
    const Texture* ks = nullptr;
    const Texture* alpha = nullptr;
    const Texture* Le = nullptr;
    const TextureRef* kd_ref = nullptr;
    const TextureRef* Le_ref = nullptr;
    const TextureRef* ks_ref = nullptr;
    const TextureRef* alpha_ref = nullptr;
    Rgb kd_inv_mean{1.0f}, ks_inv_mean{1.0f}, Le_inv_mean{1.0f};
    bool textured() const { return kd || ks; }
  };
  Vec2 uv(uint32_t patch, float b1, float b2) const;
  // Texture t (through ref's transform and wrap) at a point of `patch`, its mip level from a
  // footprint of distance * spread; and t's mean over the patch's UV triangle.
  Rgb texel(uint32_t patch, float b1, float b2, float distance, const Texture& t, const TextureRef& ref) const;
  Rgb triangle_mean(uint32_t patch, const Texture& t, const TextureRef& ref) const;
  // Level-0 texels per unit of world length along the surface, for a texture of w x h texels.
  // Fills patch_tint_ (albedo) and patch_emission_tint_ (emission), each only if asked.
  void build_patch_tints(bool albedo, bool emission);
  float texels_per_length(uint32_t patch, const Texture& t, const TextureRef& ref) const;
  // The tint from texel values (kd_texel, ks_texel: the textures' colours, or the means), capped.
  AlbedoTint tint_of(const Material& m, const MaterialTextures& mt, Rgb kd_texel, Rgb ks_texel) const;

  const Scene* scene_ = nullptr;
  std::vector<MaterialTextures> materials_;
  std::vector<AlbedoTint> patch_tint_;    // per patch; empty if nothing is textured
  std::vector<Rgb> patch_emission_tint_;  // per patch; empty if no emission is textured
  bool any_cut_out_ = false;
  float spread_ = kDefaultSpread;
};

}  // namespace metrolux
