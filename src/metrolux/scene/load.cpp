#include "metrolux/scene/load.h"

#include "metrolux/geometry/tessellate.h"
#include "metrolux/material/phong_fit.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/scene/gltf_loader.h"
#include "metrolux/scene/json_scene.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/scene/obj_loader.h"
#include "metrolux/scene/ply_loader.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <filesystem>

namespace metrolux {
namespace {

std::string builtin_list() {
  std::string s;
  for (const auto& n : builtin_scene_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

Scene load_mesh_file(const std::string& path) {
  std::string ext = lower_extension(path);
  if (ext == ".obj") return load_obj(path);
  if (ext == ".ply") return load_ply(path);
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path);
  fail("{}: unknown mesh file extension '{}' (expected .obj, .ply, .gltf or .glb)", path, ext);
}

Scene load_scene(const std::string& spec) {
  Scene scene;
  if (is_builtin_scene(spec)) {
    scene = make_builtin_scene(spec);
  } else {
    std::string ext = lower_extension(spec);
    if (ext.empty() && !std::filesystem::exists(spec))
      fail("{}: not a built-in scene name ({}) and no such file", spec, builtin_list());
    if (ext != ".obj" && ext != ".ply" && ext != ".gltf" && ext != ".glb" && ext != ".json")
      fail("{}: unknown scene file extension '{}' (expected .obj, .ply, .gltf, .glb, .json or a built-in name: {})",
           spec, ext, builtin_list());
    require_readable_file(spec, "scene file");
    scene = ext == ".json" ? load_json_scene(spec) : load_mesh_file(spec);
  }
  scene.name = spec;
  clean_mesh(scene.mesh, spec);
  if (scene.materials.empty()) fail("{}: the scene has no materials", spec);
  for (uint32_t id : scene.mesh.material_ids)
    if (id >= scene.materials.size())
      fail("{}: internal error: material id {} out of range ({} materials)", spec, id, scene.materials.size());
  fit_exact_materials(scene.materials);
  for (auto& m : scene.materials) enforce_energy_conservation(m, spec);
  return scene;
}

}  // namespace metrolux
