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

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

namespace metrolux {
namespace {

std::string builtin_list() {
  std::string s;
  for (const auto& n : builtin_scene_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The largest emitted power (pi x radiance x area, summed per material) a scene may have: finite
// as a float with 2^16 to spare for the solver's sums (FLT_MAX / 2^16 = 5.2e33).
constexpr double kMaxEmittedPower = double(std::numeric_limits<float>::max()) / 65536.0;

// Throws Error "<spec>: material 'M': ... overflow" if an emitter's power is beyond
// kMaxEmittedPower (a radiance of 3e38, finite as a float, times an area of 10 is not; the
// solver would find no patch with a finite power to shoot from).
void check_emitted_power(const Scene& scene, const std::string& spec) {
  std::vector<double> area(scene.materials.size(), 0.0);
  const auto& mesh = scene.mesh;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const uint32_t id = mesh.material_ids[t];
    if (id >= area.size() || !scene.materials[id].is_emissive()) continue;
    const auto& tri = mesh.triangles[t];
    const Vec3 a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
    const double e0[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
    const double e1[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
    const double n[3] = {e0[1] * e1[2] - e0[2] * e1[1], e0[2] * e1[0] - e0[0] * e1[2], e0[0] * e1[1] - e0[1] * e1[0]};
    area[id] += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  for (size_t m = 0; m < area.size(); ++m) {
    const Material& mat = scene.materials[m];
    const double power = std::numbers::pi * double(max_component(mat.Le)) * area[m];
    if (!(power <= kMaxEmittedPower))
      fail(
          "{}: material '{}': radiance {} over an area of {:.4g} emits {:.4g} W, beyond {:.2g}: refused (float "
          "overflow in the solver)",
          spec, mat.name, max_component(mat.Le), area[m], power, kMaxEmittedPower);
  }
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
  finish_scene(scene, spec);
  return scene;
}

void finish_scene(Scene& scene, const std::string& name) {
  scene.name = name;
  clean_mesh(scene.mesh, name);
  if (scene.materials.empty()) fail("{}: the scene has no materials", name);
  for (uint32_t id : scene.mesh.material_ids)
    if (id >= scene.materials.size())
      fail("{}: internal error: material id {} out of range ({} materials)", name, id, scene.materials.size());
  fit_exact_materials(scene.materials);
  for (auto& m : scene.materials) enforce_energy_conservation(m, name);
  check_emitted_power(scene, name);
}

}  // namespace metrolux
