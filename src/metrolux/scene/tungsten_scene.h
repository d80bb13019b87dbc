#pragma once
// Import of Tungsten (Benedikt Bitterli's renderer) scene.json files, as used by the Bitterli
// scene collection. Detected by load_json_scene() when the top level has "primitives" and
// "bsdfs".
//
// Primitives: "mesh" loads its "file"; a ".wo3" name (Tungsten's binary format) loads the ".obj"
// of the same basename instead. "smooth": true keeps OBJ normals, otherwise flat. "quad" becomes
// two triangles: Tungsten's unit quad in the local xz plane, emitting along local +y, placed by
// the transform. Transforms are {"position", "scale", "rotation" (Euler degrees, Tungsten's Y*X*Z
// order)} composed as T * R * S. "emission" (number or [r,g,b]) -> Le (front side only). Other
// primitive types (sphere, infinite_sphere, skydome, ...) are skipped with a warning.
// BSDFs (by name, or inline), albedo a (number, [r,g,b], or a texture path -> mean linear texel
// of the image decoded with stb_image via tinygltf, 0.5 grey if it cannot be decoded):
//   lambert, oren_nayar            -> kd = a
//   plastic, rough_plastic         -> kd = plastic_diffuse_albedo(a, ior, thickness * sigma_a) (the
//                                     coated substrate's albedo, see below), ks = the coat's
//                                     Fresnel reflectance averaged over the cosine-weighted
//                                     hemisphere, diffuse_fresnel(1/ior) (0.092 for 1.5), exponent
//                                     2/alpha^2 - 2 with alpha = roughness (1000 for smooth
//                                     "plastic"), clamped [1, 10000]
//   conductor, rough_conductor     -> ks = a * grey F0 of the named metal (luminance of its
//                                     normal-incidence reflectance; 0.8 if unknown), kd = 0,
//                                     exponent from roughness (1000 for smooth "conductor")
//   dielectric, rough_dielectric, thinsheet -> the primitives using it are left out (one warning
//                                     with the count): no transmission in Metrolux, and a clear
//                                     object is closer to absent than to opaque
//   null                           -> kd = 0 (only sensible on emitters)
//   anything else                  -> kd = 0.5 with a warning
// Bump maps are ignored. Camera: pinhole "transform" {position, look_at, up}, "fov" is Tungsten's
// horizontal field of view (converted to vertical), "resolution" [w, h].
#include "metrolux/scene/scene.h"

#include <nlohmann/json.hpp>

#include <string>

namespace metrolux {

// `root` is the parsed scene.json at `path`. The mesh is not yet cleaned.
Scene load_tungsten_scene(const std::string& path, const nlohmann::json& root);

namespace tungsten {
// Tungsten's Fresnel::dielectricReflectance(eta, cos_i): unpolarised reflectance, 1 under total
// internal reflection (sin_t = eta sin_i).
double dielectric_reflectance(double eta, double cos_i);
// Cosine-weighted hemispherical mean of dielectric_reflectance(eta, .) (Tungsten's
// computeDiffuseFresnel): about 0.092 for eta = 1/1.5 (from the air), 0.596 for eta = 1.5 (inside).
double diffuse_fresnel(double eta);
// Hemispherical albedo of the diffuse part of Tungsten's plastic for cosine-weighted incidence:
//   (1 - F_out)^2 / ior^2 * a / (1 - a F_in) * exp(-2 absorption)
// with F_out = diffuse_fresnel(1/ior), F_in = diffuse_fresnel(ior) (PlasticBsdf::eval: the
// substrate term (1-Fi)(1-Fo) eta^2 a / (pi (1 - a F_in)), integrated over both directions;
// absorption = thickness * sigma_a, taken at normal incidence both ways). a is clamped to [0, 1].
Rgb plastic_diffuse_albedo(Rgb albedo, double ior, Rgb absorption);
// The same with f_in = diffuse_fresnel(ior) and f_out = diffuse_fresnel(1/ior) given (computed
// once for every texel of an albedo texture).
Rgb plastic_diffuse_albedo(Rgb albedo, double ior, Rgb absorption, double f_in, double f_out);
}  // namespace tungsten

}  // namespace metrolux
