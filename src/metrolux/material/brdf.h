#pragma once
// Diffuse + modified-Phong BRDF of a Material, in the local shading frame (z = surface normal of
// the side the light arrives on). Directions wi (toward the light) and wo (toward the viewer)
// both point away from the surface; if either has z <= 0 the BRDF is 0.
//
//   f(wi, wo)  = kd/pi + ks * lobe(wi, wo),  lobe = (n+2)/(2 pi) * max(0, dot(reflect(wi), wo))^n
//   rho(wi)    = kd + ks * g_n(cos_i)                    directional albedo, <= kd + ks <= 1
//   Δf(wi, wo) = f - rho(wi)/pi = ks * (lobe - g_n(cos_i)/pi)      (kd cancels; ALGORITHM.md §1)
//   Δa(wi)     = ∫ |Δf| cos dw = ks * h_n(cos_i)
//
// g_n and h_n depend only on the exponent and cos_i; GlossyTables holds them tabulated.
#include "metrolux/material/material.h"
#include "metrolux/math/vec.h"

#include <memory>
#include <vector>

namespace metrolux {

// The lobe's own functions of the exponent n.
float phong_lobe(float exponent, Vec3 wi, Vec3 wo);  // (n+2)/(2pi) cos^n(alpha), 0 below horizon

// Tables of g_n(cos) = ∫ lobe cos dw and h_n(cos) = ∫ |lobe - g_n/pi| cos dw over the
// hemisphere, for one exponent, on a grid in cos_i with linear interpolation.
class GlossyTable {
 public:
  explicit GlossyTable(float exponent, int resolution = 64);
  float exponent() const { return exponent_; }
  float g(float cos_i) const;  // glossy directional albedo per unit ks
  float h(float cos_i) const;  // albedo of |lobe - g/pi| per unit ks
 private:
  float exponent_;
  std::vector<float> g_, h_;
};

// Per-scene BRDF evaluator: one GlossyTable per distinct exponent of glossy materials.
class Brdfs {
 public:
  explicit Brdfs(const std::vector<Material>& materials);
  const Material& material(uint32_t id) const { return materials_[id]; }

  Rgb f(uint32_t mat, Vec3 wi, Vec3 wo) const;
  Rgb rho(uint32_t mat, float cos_i) const;
  Rgb delta_f(uint32_t mat, Vec3 wi, Vec3 wo) const;
  Rgb delta_a(uint32_t mat, float cos_i) const;

  // Samples wo given wi: picks diffuse or glossy by the luminance of kd and ks * g(cos_i), then
  // cosine or lobe sampling. Returns false if no direction could be made (black BRDF or a lobe
  // sample below the horizon: then wo.z <= 0 and the caller treats the sample as absorbed).
  // pdf_w is the mixture density of wo (pdf(mat, wi, wo)).
  struct Sample { Vec3 wo; float pdf_w = 0; Rgb f; };
  bool sample(uint32_t mat, Vec3 wi, float u_select, float u1, float u2, Sample& out) const;
  float pdf(uint32_t mat, Vec3 wi, Vec3 wo) const;

 private:
  std::vector<Material> materials_;
  std::vector<int> table_of_;  // material -> index into tables_ (-1: not glossy)
  std::vector<std::unique_ptr<GlossyTable>> tables_;
};

// Samples the Phong lobe around the unit axis r (pdf_w = (n+1)/(2pi) cos^n(angle to r), over
// the whole sphere). u in [0,1)^2.
Vec3 sample_phong_lobe(float exponent, Vec3 axis, float u1, float u2);
float phong_lobe_pdf_w(float exponent, Vec3 axis, Vec3 w);

}  // namespace metrolux
