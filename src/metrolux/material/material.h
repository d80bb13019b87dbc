#pragma once
// Surface material (docs/DESIGN.md §2.2, §2.4, §2.8). The solver's BRDF f(wi, wo) = kd/pi + ks * (n+2)/(2 pi)
// cos^n(alpha), alpha the angle between wo and the mirror direction of wi (energy-conserving modified Phong, Lafortune
// & Willems 1994), plus diffuse emission Le. Both sides of a surface reflect with the same BRDF; emission leaves the
// front side (along the triangle's winding normal) only, unless two_sided_emission.
#include "metrolux/material/bsdf.h"
#include "metrolux/math/vec.h"
#include "metrolux/texture/texture.h"

#include <string>
#include <vector>

namespace metrolux {

// How a material's alpha (its alpha_map's alpha channel times `alpha`) cuts it out
// (docs/DESIGN.md §2.8): opaque ignores it; mask makes a point with alpha < alpha_cutoff absent for
// every ray; blend makes it absent with probability 1 - alpha (a stochastic cutoff).
enum class AlphaMode : uint8_t { opaque, mask, blend };

// Multipliers of a material's kd and ks at a point or over a patch (its textures' texel / mean:
// world/surface_texture.h). The exact materials (material/bsdf.h) take tint.kd on their albedo
// (and a dielectric's on its transmittance too); ks is the modified Phong's alone.
struct AlbedoTint {
  Rgb kd{1.0f}, ks{1.0f};
  bool identity() const { return kd == Rgb(1.0f) && ks == Rgb(1.0f); }
};

struct Material {
  std::string name;
  Rgb kd{0.5f};           // diffuse reflectance (albedo of the diffuse part)
  Rgb ks{0.0f};           // glossy reflectance (albedo of the lobe at normal incidence)
  float exponent = 1.0f;  // modified-Phong exponent n >= 0
  Rgb Le{0.0f};           // emitted radiance (W sr^-1 m^-2 per channel, or scene units)
  bool two_sided_emission = false;
  // The exact material of per-pixel shading (material/bsdf.h). Type phong (the default): the
  // modified Phong above is exact. Any other type: kd, ks and exponent are the solver's fit of
  // it (material/phong_fit.h), which the loaders fill in.
  BsdfParams bsdf = BsdfParams{};
  // The solver's directional albedo of the exact material at the nodes of material/phong_fit.h
  // (solver_albedo_node), which Brdfs::rho, delta_f and delta_a follow instead of the Phong's
  // own kd + ks g_n (docs/DESIGN.md §2.4); empty (phong, lambert): the Phong's own.
  std::vector<Rgb> solver_albedo{};
  // Textures (docs/DESIGN.md §2.8), indices into Scene::textures. The loaders make each textured
  // constant (kd, ks, Le, an exact material's albedo) the texture's mean colour times its factor;
  // the parameter at a point is the constant times texel / mean (AlbedoTint). alpha_map's alpha
  // channel (or its red channel if it has none) times `alpha` is the coverage of AlphaMode.
  TextureRef kd_map{}, ks_map{}, Le_map{}, alpha_map{};
  float alpha = 1.0f;
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;

  bool is_textured() const { return kd_map.valid() || ks_map.valid() || Le_map.valid(); }
  bool is_cut_out() const { return alpha_mode != AlphaMode::opaque; }
  bool is_emissive() const { return max_component(Le) > 0; }
  bool is_glossy() const { return max_component(ks) > 0; }
  // The exact material is the solver's diffuse reflector: per-pixel gathers may stop on it.
  bool is_exactly_diffuse() const {
    return !is_glossy() && (bsdf.type == BsdfType::phong || bsdf.type == BsdfType::lambert);
  }
  bool emits_from(bool front_side) const { return is_emissive() && (front_side || two_sided_emission); }
};

// Adds `offset` to every valid texture id of the material (merging scenes' texture sets).
void offset_texture_ids(Material& material, int32_t offset);

// Energy check at load (docs/DESIGN.md §2.2): if kd + ks > 1 in a channel, both are scaled down in that
// channel so that kd + ks = 1 (ratio kept) and a warning naming `where` and the material is
// logged. Negative or non-finite values are clamped to 0 the same way. Returns true if changed.
bool enforce_energy_conservation(Material& material, const std::string& where);

}  // namespace metrolux
