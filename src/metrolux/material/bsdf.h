#pragma once
// The exact materials of per-pixel shading (docs/DESIGN.md §2.4): the BSDF models a scene file
// can name, their parameters, and evaluation, density and sampling of each in the local shading
// frame. One model per file (lambert.cpp, conductor.cpp, dielectric.cpp, thin_dielectric.cpp,
// coated_diffuse.cpp, gltf_pbr.cpp); the paper's modified Phong (brdf.h) and the mixture of two
// materials are dispatched by Brdfs, which holds every material of a scene.
//
// Conventions (all functions below):
// - Local frame: z = the shading normal on the side of the viewer, so wo.z > 0 always.
//   wo points to the viewer, wi to the light; both unit. wi.z > 0: reflection; wi.z < 0:
//   transmission to the other side.
// - `front`: the viewer is on the front side of the surface (the side its winding normal points
//   to, the outside of a closed dielectric). A dielectric's relative index seen from the viewer
//   is eta = ior if front, 1/ior if not.
// - eval returns the non-delta part of f(wo, wi) (radiance transport: a refracted radiance is
//   scaled by 1/eta^2); pdf its solid-angle density under sample (the non-delta lobes only,
//   times their selection probability); both 0 where the model has nothing.
// - sample draws wi from (u_select, u1, u2) in [0,1)^3. A delta lobe (mirror, smooth glass)
//   returns delta = true, pdf_w = the probability of choosing that lobe and f such that
//   f |wi.z| / pdf_w is the sample's weight. A non-delta sample has f = eval(wo, wi) and
//   pdf_w = pdf(wo, wi) > 0.
#include "metrolux/math/vec.h"

#include <cstdint>
#include <string>

namespace metrolux {

enum class BsdfType : uint8_t {
  phong,            // the paper's modified Phong of Material::kd/ks/exponent (brdf.h); the default
  lambert,          // albedo / pi
  conductor,        // GGX (alpha) or smooth (mirror) metal of complex index eta + i k, tinted by albedo
  dielectric,       // GGX or smooth interface of index ior: reflection + refraction with Fresnel
  thin_dielectric,  // a thin sheet of index ior (window glass): Fresnel reflection, straight transmission
  coated_diffuse,   // diffuse base (albedo) under a GGX or smooth dielectric coat of index ior
  gltf_pbr,         // glTF 2.0 metallic-roughness (+ KHR_materials_transmission thin-walled, ior)
  mixture,          // mix_weight * material mix_a + (1 - mix_weight) * material mix_b
};

// The name a scene file or a message uses for the type ("phong", "lambert", ...).
const char* bsdf_type_name(BsdfType type);

struct BsdfParams {
  BsdfType type = BsdfType::phong;
  // lambert, coated_diffuse: diffuse albedo; gltf_pbr: base colour; conductor: a tint on the
  // Fresnel reflectance; dielectric, thin_dielectric: a tint on the reflected lobe (1: clear).
  Rgb albedo{1.0f};
  Rgb transmittance{1.0f};  // dielectric, thin_dielectric: a tint on the transmitted lobe
  float alpha = 0.0f;       // GGX width (material/microfacet.h); < kMinMicrofacetAlpha: smooth
  float ior = 1.5f;         // dielectric, thin_dielectric, coat, gltf_pbr: index of the material (> 1)
  Rgb eta{0.2f, 0.92f, 1.1f}, k{3.9f, 2.45f, 2.14f};  // conductor: complex index (default Cu)
  Rgb coat_absorption{0.0f};                          // coated_diffuse: sigma_a * thickness of the coat
  float metallic = 0.0f;                              // gltf_pbr
  float transmission = 0.0f;                          // gltf_pbr: KHR_materials_transmission factor
  uint32_t mix_a = 0, mix_b = 0;                      // mixture: material ids
  float mix_weight = 0.5f;                            // mixture: weight of mix_a
  // Derived by prepare_bsdf (not set by loaders): coated_diffuse's internal diffuse reflectance
  // of the coat, diffuse_fresnel(1 / ior).
  float coat_internal = -1.0f;
};

// Fills the derived fields of p (call once after the parameters are set; Brdfs does).
void prepare_bsdf(BsdfParams& p);

struct BsdfSample {
  Vec3 wi;
  Rgb f;
  float pdf_w = 0;
  bool delta = false;
};

// The model functions, dispatched on p.type (not phong or mixture: Brdfs handles those).
Rgb bsdf_eval(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi);
float bsdf_pdf(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi);
bool bsdf_sample(const BsdfParams& p, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out);

// True if the model sends light to the other side (dielectric, thin sheet, glTF transmission).
bool bsdf_transmits(const BsdfParams& p);
// True if every lobe of the model is a delta (mirror, smooth dielectric, thin sheet): eval is 0.
bool bsdf_is_delta(const BsdfParams& p);
// True if the model is a pure diffuse reflector (lambert).
inline bool bsdf_is_lambert(const BsdfParams& p) { return p.type == BsdfType::lambert; }

// --- one model per file (same contract as bsdf_eval / bsdf_pdf / bsdf_sample) ---------------
#define METROLUX_BSDF_MODEL(name)                                      \
  Rgb name##_eval(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi);  \
  float name##_pdf(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi); \
  bool name##_sample(const BsdfParams& p, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out);
METROLUX_BSDF_MODEL(lambert)
METROLUX_BSDF_MODEL(conductor)
METROLUX_BSDF_MODEL(dielectric)
METROLUX_BSDF_MODEL(thin_dielectric)
METROLUX_BSDF_MODEL(coated_diffuse)
METROLUX_BSDF_MODEL(gltf_pbr)
#undef METROLUX_BSDF_MODEL

// Shared by the microfacet models: the GGX reflection lobe D G / (4 wo.z wi.z) without its
// Fresnel factor and its density under visible-normal sampling, for wo.z, wi.z > 0 (0 else);
// h receives the half vector.
float ggx_reflection(float alpha, Vec3 wo, Vec3 wi, float* pdf_w, Vec3* h);
// A reflection sample of that lobe: false if the reflected direction is below the horizon.
bool ggx_sample_reflection(float alpha, Vec3 wo, float u1, float u2, Vec3& wi);

}  // namespace metrolux
