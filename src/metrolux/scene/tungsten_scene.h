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
// primitive types (sphere, skydome, ...) are skipped with a warning; "infinite_sphere" is the sky
// (an image file or a radiance as its emission, scene/environment.h).
// BSDFs (by name, or inline), albedo a (number, [r,g,b], or a texture path: the exact material's
// albedo is the texture's mean and the texture its kd_map, looked up per point; 0.5 grey with a
// warning if it cannot be decoded), each
// mapped to its exact material (material/bsdf.h; the solver's Phong fit of it is made by
// load_scene, material/phong_fit.h). "rough_*" types: GGX alpha = roughness (Tungsten's), another
// "distribution" is imported as GGX with a warning:
//   lambert, oren_nayar            -> lambert of albedo a
//   plastic, rough_plastic         -> coated_diffuse: base a under a coat of "ior" (1.5), coat
//                                     absorption sigma_a * thickness
//   conductor, rough_conductor     -> conductor of the named "material" (Cu if absent; an unknown
//                                     name warns and uses Cu) or explicit "eta"/"k", tinted by a
//   mirror                         -> a smooth conductor of reflectance 1
//   dielectric, rough_dielectric   -> dielectric of "ior" (1.5), both lobes tinted by a
//   thinsheet                      -> thin_dielectric of "ior" (interference ignored, warned)
//   null                           -> kd = 0 (only sensible on emitters)
//   transparency                   -> its "base" bsdf (a name or an object) cut out
//                                     stochastically (AlphaMode::blend) by "alpha" (a number or a
//                                     bitmap: the mean of its channels, linear)
//   anything else                  -> the modified Phong kd = 0.5 with a warning naming it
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
}  // namespace tungsten

}  // namespace metrolux
