#pragma once
// glTF 2.0 loading (.gltf + external buffers, or .glb) via tinygltf (the Debian shared library,
// so no TINYGLTF_IMPLEMENTATION here).
//
// Geometry: the default scene (scene 0 if none is set; all root nodes if there are no scenes)
// is walked with full node transforms (matrix or T*R*S); a mesh used by several nodes is
// instanced once per node. Primitive modes TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN are
// loaded; points and lines are skipped with a warning. NORMAL is kept as shading normals if every
// primitive has it.
// Materials (metallic-roughness -> modified Phong), with base = baseColorFactor:
//   kd = base * (1 - metallic); ks = mix(0.04, base, metallic), reduced so that kd + ks <= 1;
//   exponent n = 2 / alpha^2 - 2 with alpha = roughness^2, clamped to [1, 10000];
//   Le = emissiveFactor * KHR_materials_emissive_strength.emissiveStrength.
//   baseColorTexture -> kd_map (and ks_map if metallic >= 0.5), emissiveTexture -> Le_map, each
//   with its sampler's wrap modes and KHR_texture_transform; TEXCOORD_0 -> the mesh's UVs.
//   alphaMode MASK (alphaCutoff) and BLEND (a stochastic cutoff) -> an alpha mask from the base
//   colour's alpha times baseColorFactor's.
//   Primitives without a material get default_material() (grey kd 0.75).
//   The exact material of per-pixel shading (material/bsdf.h) is gltf_pbr of the same base,
//   metallic and alpha = roughness^2, with KHR_materials_ior and KHR_materials_transmission
//   (thin-walled); load_scene replaces the Phong values above by the solver's fit of it
//   (material/phong_fit.h). alphaMode BLEND is rendered opaque with a warning.
// Camera: the first perspective camera met in the scene graph (depth first) becomes
// Scene::camera (has_camera = true): eye = node origin, looking along the node's -z, up +y;
// yfov radians -> degrees; height 512, width = round(512 * aspectRatio) (512 if unset).
#include "metrolux/scene/scene.h"

#include <string>

namespace metrolux {

// Throws Error naming the file for a missing/unreadable file, malformed JSON or binary chunk,
// missing external buffer (.bin, named), accessors out of buffer range, or no triangles.
// The mesh is not yet cleaned.
Scene load_gltf(const std::string& path);

// Modified-Phong approximation of a glTF metallic-roughness material (see above).
Material gltf_pbr_to_phong(const std::string& name, Rgb base_color, float metallic, float roughness, Rgb emission);

}  // namespace metrolux
