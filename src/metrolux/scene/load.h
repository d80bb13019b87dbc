#pragma once
// Scene loading entry point: a built-in name, a mesh file (.obj .ply .gltf .glb) or a JSON
// scene file (.json: Metrolux's own format, or a Tungsten scene.json). The result is cleaned
// (clean_mesh) and energy-checked but not tessellated. Throws metrolux::Error naming the file
// and the problem on any bad input.
#include "metrolux/scene/scene.h"

#include <string>

namespace metrolux {

Scene load_scene(const std::string& spec);

// What load_scene does after reading: cleans the mesh (clean_mesh), checks the material ids and
// applies the energy and emitted-power checks to the materials; messages name `name`. For scenes made in memory
// (the Python module's Scene.from_arrays).
void finish_scene(Scene& scene, const std::string& name);

// Loads one mesh file by its extension (.obj .ply .gltf .glb) without cleaning or the energy
// check (used by load_scene and by JSON scenes). Throws Error naming the file for a missing file
// or an unknown extension.
Scene load_mesh_file(const std::string& path);

}  // namespace metrolux
