#pragma once
// Metrolux JSON scene files (.json), and dispatch to the Tungsten importer.
//
// Format (every top-level key optional except that the scene must end up with triangles):
// {
//   "meshes": [                                  // loaded in order and merged
//     { "file": "box.obj",                       // .obj .ply .gltf .glb, relative to the JSON file
//       // or "builtin": "cornell"               //   a built-in scene's geometry and materials
//       "transform": { "translate": [x,y,z],     // applied as T * R * S (scale first)
//                      "scale": s | [sx,sy,sz],
//                      "rotate_deg": [ax,ay,az,angle] },  // about the axis, right-handed
//                  // or { "matrix": [16 numbers, row-major 4x4, last row 0 0 0 1] }
//       "material": { ...override... } }         // applied to every material of this mesh
//   ],
//   "materials": { "<name>": { ...override... } },  // applied to materials of that name
//   "emitters": [ { "type": "quad", "corner": [..], "edge1": [..], "edge2": [..],
//                   "radiance": r | [r,g,b], "two_sided": false, "kd": 0 } ],
//                 // two triangles; the front (emitting) side is along edge1 x edge2
//                 { "type": "point", "position": [..], "intensity": I | [r,g,b] },   // W/sr
//                 { "type": "spot", "position": [..], "direction": [..], "intensity": ..,
//                   "outer_deg": 45, "inner_deg": 0 } ],  // scene/point_light.h
//   "sky": r | [r,g,b],                         // uniform environment radiance (scene/lights.h)
//       or { "file": "sky.exr",                 // an equirectangular .exr/.hdr/.pfm (relative to the JSON)
//            // or "radiance": r | [r,g,b]
//            "rotate_deg": 0, "scale": 1 },     // scene/environment.h
//   "sun": { "direction": [x,y,z],              // toward the sun
//            "irradiance": E | [r,g,b],         // on a surface facing it
//            "diameter_deg": 0.53 },
//   "camera": { "eye": [..], "target": [..], "up": [0,1,0], "fov": 40 /* vertical, degrees */,
//               "width": 512, "height": 512 },
//   "render": { "method": "metropolis", "rays": 1000000, "time_seconds": 10, "spp": 4,
//               "seed": 1, "patches": 20000, ... }  // -> Scene::settings: any key of the
//                        // settings table (cli/settings.h, README "Options"); CLI options win
// }
// A material override object may set "kd", "ks", "Le" (number or [r,g,b]; "emission" is an alias
// of "Le"), "exponent" and "two_sided_emission"; named overrides are applied first, then the
// mesh's own. A mesh file's own camera (glTF) is ignored; the JSON "camera" sets the camera.
// Unknown keys log a warning; a wrong type throws Error naming the file and the key path.
//
// A JSON file whose top level has both "primitives" and "bsdfs" is a Tungsten scene and is
// imported by load_tungsten_scene() (tungsten_scene.h).
#include "metrolux/scene/scene.h"

#include <string>

namespace metrolux {

// Loads a .json scene (either dialect). The mesh is not yet cleaned.
Scene load_json_scene(const std::string& path);

// A material override object (the keys above) applied to `m`, as a JSON scene's "materials" and
// a mesh's "material" are; `where` and `key` name it in messages ("<where>: <key>.kd: ...").
// Throws Error for a wrong type, warns about unknown keys. (The Python module's
// Scene.from_arrays reads its materials through this.)
void apply_material_json(Material& m, const nlohmann::json& o, const std::string& where, const std::string& key);

}  // namespace metrolux
