#pragma once
// Baking the patch solution into a vertex-coloured mesh (`metrolux render --bake OUT`).
//
// What is stored: the tessellated mesh with, per vertex, the direction-independent outgoing
// radiance Le + Ld (RadianceState::main_radiance) of the patch side it belongs to, smoothed over
// the mesh by render/vertex_radiance.h (area-weighted average of the adjacent patches, vertices
// split at material boundaries and creases sharper than 30 degrees), times 2^exposure_stops.
// Values are linear and not clamped.
//
// Sides: every patch has two. A side is written if it carries light (Lum(Le + Ld) > 0): the
// front side with the mesh's winding, the back side as a copy of the triangle with reversed
// winding (so its geometric normal faces the back). A patch lit on both sides (a thin wall lit
// from both sides) is written twice; a patch lit on neither side is written once, front side,
// black (so the geometry stays complete). In closed scenes the outside of the walls receives no
// light, so it costs nothing.
//
// Formats, by extension:
//   .ply  binary little-endian: vertex {float x, y, z, float red, green, blue} (linear radiance),
//         face {list uchar uint vertex_indices}; header comment "metrolux radiance_scale S".
//   .gltf glTF 2.0 JSON with the buffer embedded as base64 (one self-contained file);
//   .glb  binary glTF 2.0. Both: one mesh, one triangle primitive with POSITION (float VEC3),
//         COLOR_0 (float VEC3, linear: glTF vertex colours are linear) and uint32 indices, and an
//         unlit material (KHR_materials_unlit, baseColorFactor 1) so viewers show the baked
//         radiance as is. Viewers clip COLOR_0 above 1: lower --exposure if the bake looks
//         burnt out. asset.extras.metrolux_radiance_scale holds 2^exposure_stops.
// Written with tinygltf (TinyGLTF::WriteGltfSceneToFile).
#include "metrolux/geometry/mesh.h"
#include "metrolux/render/vertex_radiance.h"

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
  float exposure_stops = 0.0f;  // colours are radiance * 2^exposure_stops
  float crease_angle_deg = kDefaultCreaseAngleDeg;
};

struct BakeMesh {
  std::vector<Vec3> positions;
  std::vector<Rgb> colors;  // per vertex, already scaled
  std::vector<std::array<uint32_t, 3>> triangles;
  float radiance_scale = 1.0f;
  size_t front_faces = 0, back_faces = 0, dark_faces = 0;  // written sides by kind
};

// Builds the bake of `mesh` from per-triangle side radiance (one value per triangle each).
// front_weights / back_weights: per-triangle weights of the vertex averages (empty: the areas;
// from a state: the open areas at contacts, World::open_areas).
BakeMesh make_bake_mesh(const TriangleMesh& mesh, const std::vector<Rgb>& front_radiance,
                        const std::vector<Rgb>& back_radiance, const BakeOptions& options = {},
                        const std::vector<float>& front_weights = {}, const std::vector<float>& back_weights = {});
// The same from a solver state (its world's tessellated mesh, main_radiance of each side).
BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options = {});

// Writes by extension (bake_format_of). Throws metrolux::Error naming the path on failure.
void write_bake(const BakeMesh& bake, const std::string& path);

}  // namespace metrolux
