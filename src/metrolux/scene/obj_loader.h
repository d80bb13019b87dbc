#pragma once
// Wavefront OBJ + MTL loading (tinyobjloader). Faces are fan-triangulated by tinyobjloader
// (quads along their shorter diagonal); CRLF files and negative (relative) indices work.
//
// MTL mapping (see mtl_to_material):
//   Kd -> kd, Ks -> ks, Ns -> exponent (clamped to [0, 10000]), Ke -> Le.
//   illum 0 and 1 (no specular term in the MTL model) -> ks = 0.
//   Ka with any channel > 1 and no Ke -> emission Le = Ka (embree's convention, used by the
//     tinyobjloader Cornell box: `Ka 20 20 20`); an info line is logged. Ka <= 1 is ignored.
//   Refractive illum models (4, 6, 7, 9) -> the exact material (material/bsdf.h) is a smooth
//     dielectric of index Ni (1.5 with a warning if Ni <= 1), its transmission tinted by 1 - Tf
//     (G3D's reading, in which McGuire's archive is written; white if that is black), reflection
//     by Fresnel alone; kd/ks/exponent become the solver's
//     fit of it at load (material/phong_fit.h). Every other illum model stays the paper's
//     modified Phong of Kd/Ks/Ns. Dissolve d < 1 on an opaque model is not supported: rendered
//     opaque, one warning per material. Tf and Ni on an opaque model are ignored.
//   map_Kd / map_Ks / map_Ke -> kd_map / ks_map / Le_map (the texture replaces Kd and Ks; it scales
//     Ke, or is the emission if Ke is black); map_d -> an alpha mask (cutoff 0.5), and then a
//     dissolve d < 1 is that mask's, not a warning. Options -clamp, -s, -o are honoured. A texture
//     file that does not exist is a warning (constant colour kept).
//   Faces without a material (no usemtl, or an unknown name) get default_material() (kd 0.75).
//   load_scene() runs enforce_energy_conservation() on every material.
// Shading normals are kept if every face corner of the file has a `vn` index; texture coordinates
// (vt) are kept as (u, 1 - v) (math/vec.h).
#include "metrolux/scene/scene.h"

#include <string>

namespace metrolux {

struct ObjLoadOptions {
  bool use_mtl = true;       // false: ignore mtllib/usemtl, one default material
  bool keep_normals = true;  // false: drop vn data (flat shading)
  bool keep_uvs = true;      // false: drop vt data
};

// Loads the OBJ (and its MTL files, searched next to it) into a Scene with mesh and materials
// (no camera, not yet cleaned). Throws Error naming the file for a missing/unreadable file, a
// missing MTL (naming the .mtl and the .obj), a face with fewer than 3 or out-of-range vertex
// indices (malformed or truncated file), or a file with no faces.
Scene load_obj(const std::string& path, const ObjLoadOptions& options = {});

}  // namespace metrolux
