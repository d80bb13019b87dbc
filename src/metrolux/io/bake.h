#pragma once
// Baking the patch solution into an engine-ready vertex-coloured mesh (`metrolux render --bake
// OUT`, `metrolux bake SCENE OUT`).
//
// What is stored, per vertex: the direction-independent outgoing radiance Le + Ld
// (RadianceState::main_radiance) of the patch side the vertex belongs to, smoothed over the mesh
// by render/vertex_radiance.h (area-weighted average of the adjacent patches; vertices split at
// material boundaries and at creases sharper than 30 degrees):
//   _RADIANCE  the HDR radiance, linear, in the scene's radiance units, NOT scaled or clamped;
//   COLOR_0    min(1, max(0, radiance * 2^exposure_stops)): linear display colour (glTF vertex
//              colours are linear), clipped to [0, 1] as glTF requires;
//   NORMAL     the unit normal of that side (area-weighted geometric normals of the smooth
//              vertex's patches; negated on the back side).
//
// Sides: every patch has two and BOTH are always written: the front side with the mesh's
// winding, the back side as a copy of the triangle with reversed winding (its normal faces the
// back). The material is single-sided (glTF doubleSided = false), so back-face culling shows the
// side that faces the viewer. The mesh (vertex count and order, triangles) therefore depends only
// on the scene and the tessellation settings, never on the seed or on where the light is, and a
// new bake can replace an old one in a pipeline.
//
// Groups: one group per material that has patches (except options.exclude_materials), in material order, named after
// the material
// ("material_<id>" if the material has no name); within a group the triangles follow the patch
// order (front copy, then back copy, of each patch), vertices are numbered on first use.
//
// Units: positions are scene units times metres_per_unit (glTF is in metres; the scene's unit is
// unknown, so the default 1 treats it as metres). Radiance is independent of the length unit.
//
// Formats, by extension:
//   .gltf glTF 2.0 JSON with the buffer embedded as base64 (one self-contained file);
//   .glb  binary glTF 2.0. Both: one node and one mesh per group (named after the material, the
//         material named the same), one triangle primitive with POSITION, NORMAL, COLOR_0 (float
//         VEC3), _RADIANCE (float VEC3) and uint32 indices, and an unlit material
//         (KHR_materials_unlit, baseColorFactor 1) so viewers show COLOR_0 as is.
//         asset.extras.metrolux records the exposure, the radiance scale 2^exposure, the
//         metres per scene unit and what each attribute holds. Written with tinygltf.
//         Textured groups (below) add TEXCOORD_0 (float VEC2) and the material's
//         baseColorTexture (the texture embedded as an sRGB PNG, its wrap modes in a sampler)
//         with baseColorFactor = kd / mean(texture), and their COLOR_0 is the LIGHT, not the
//         radiance, so that a viewer's base colour x COLOR_0 is the textured surface's radiance
//         (engines multiply baked light by their own albedo the same way).
//
// Textured groups (BakeOptions::textures set, the group's material has a kd_map and the mesh has
// UVs; docs/DESIGN.md §8.2): vertices are also split where the mesh's UVs are (a UV seam), and
//   light = Ld / rho_patch + Le   per side (Ld = radiance - Le the reflected part, rho_patch the
//           side's patch reflectance, BakeOptions::reflectance), smoothed over the vertices like
//           the radiance; COLOR_0 = min(1, max(0, light * 2^exposure_stops)) in glTF.
// For a diffuse patch lit uniformly, base colour (kd ⊙ texel / mean) x light is its radiance at
// each texel, as the renderer's final gather reads it (world/surface_texture.h albedo_ratio).
//
//   .ply  binary little-endian, all groups in one mesh: vertex {float x y z, float nx ny nz,
//         uchar red green blue (COLOR_0 sRGB-encoded, as Blender and MeshLab read PLY colours),
//         float radiance_r radiance_g radiance_b (= _RADIANCE)}, face {list uchar uint
//         vertex_indices, uint material_index}; header comments give the exposure, the
//         radiance scale, the metres per unit and the material names.
#include "metrolux/geometry/mesh.h"
#include "metrolux/material/material.h"
#include "metrolux/render/vertex_radiance.h"
#include "metrolux/texture/texture.h"

#include <array>
#include <string>
#include <vector>

namespace metrolux {

class RadianceState;

enum class BakeFormat { ply, gltf, glb };
// From the extension (case-insensitive) of path; throws metrolux::Error naming the path and the
// supported extensions otherwise.
BakeFormat bake_format_of(const std::string& path);

struct BakeOptions {
  float exposure_stops = 0.0f;   // COLOR_0 = clamp(radiance * 2^exposure_stops, 0, 1)
  float metres_per_unit = 1.0f;  // positions are written times this (> 0, finite)
  float crease_angle_deg = kDefaultCreaseAngleDeg;
  // Materials whose triangles are left out (make_bake_mesh(state) puts the scene's
  // unsplit_materials here: the sky enclosure, which is lighting, not scene geometry).
  std::vector<uint32_t> exclude_materials;
  // The materials' textures (the scene's set; it must outlive the call): groups of a material
  // with a kd_map on a mesh with UVs become textured. nullptr: every group is vertex-coloured.
  const TextureSet* textures = nullptr;
  // Per triangle, the reflectance rho of its patch (kd ⊙ tint.kd + ks ⊙ tint.ks integrated over
  // the patch: world/surface_texture.h) that turns a textured side's radiance into light; empty:
  // kd + ks of its material.
  std::vector<Rgb> reflectance;
  // Per triangle, the multiplier of its material's Le over the patch (an emission texture's mean
  // over it / the texture's mean: SurfaceTextures::patch_emission_tint), so that light = Ld /
  // rho_patch + Le subtracts the patch's own emission; empty: 1.
  std::vector<Rgb> emission_tint;
};

// The image of a textured group's base colour: level 0 of the material's kd_map.
struct BakeTexture {
  std::string name;  // the texture's name (its file)
  std::string png;   // 8-bit sRGB PNG of its linear texels (clamped to [0, 1]); RGBA with the
                     // material's coverage (alpha map sampled at each texel) if it is cut out
  Wrap wrap_u = Wrap::repeat, wrap_v = Wrap::repeat;
};

// One node / mesh / material of the bake.
struct BakeGroup {
  std::string name;                                // the material's name, or "material_<id>"
  uint32_t material_id = 0;                        // index into the scene's materials
  std::vector<Vec3> positions, normals;            // metres; unit normals
  std::vector<Rgb> radiance;                       // _RADIANCE: HDR, unscaled, >= 0
  std::vector<Rgb> colors;                         // COLOR_0: in [0, 1]
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into this group's vertices
  // Textured groups only (texture >= 0), one per vertex like the above:
  int texture = -1;             // index into BakeMesh::textures; -1: vertex-coloured
  Rgb base_color_factor{1.0f};  // kd / mean(texture), in [0, 1]
  // A cut-out material's alpha (docs/DESIGN.md §8.8): its mode and cutoff, and the constant
  // coverage (Material::alpha) where the texture carries none; the coverage texels are the
  // texture's PNG alpha. opaque for every other group.
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;
  float alpha_factor = 1.0f;
  std::vector<Vec2> uvs;   // TEXCOORD_0: the mesh's UV with the texture's transform applied
  std::vector<Rgb> light;  // Ld / rho_patch + Le, >= 0, unscaled (COLOR_0 = min(1, light * scale))
};

struct BakeMesh {
  std::vector<BakeGroup> groups;
  std::vector<BakeTexture> textures;
  float exposure_stops = 0.0f;
  float radiance_scale = 1.0f;  // 2^exposure_stops
  float metres_per_unit = 1.0f;
  size_t clipped_vertices = 0;  // vertices whose scaled radiance exceeded 1 in some channel
  size_t vertex_count() const;
  size_t triangle_count() const;
};

// Builds the bake of `mesh` (materials: the scene's, indexed by mesh.material_ids) from
// per-triangle side radiance (one value per triangle each). front_weights / back_weights:
// per-triangle weights of the vertex averages (empty: the areas; from a state: the open areas at
// contacts, World::open_areas). Throws Error on mismatched sizes or a bad metres_per_unit.
BakeMesh make_bake_mesh(const TriangleMesh& mesh, const std::vector<Material>& materials,
                        const std::vector<Rgb>& front_radiance, const std::vector<Rgb>& back_radiance,
                        const BakeOptions& options = {}, const std::vector<float>& front_weights = {},
                        const std::vector<float>& back_weights = {});
// The same from a solver state (its world's tessellated mesh and materials, main_radiance of
// each side, the open areas as weights, the scene's textures and each patch's textured
// reflectance), leaving out the sky enclosure (Scene::unsplit_materials).
BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options = {});

// Writes by extension (bake_format_of). Throws metrolux::Error naming the path on failure.
void write_bake(const BakeMesh& bake, const std::string& path);

}  // namespace metrolux
