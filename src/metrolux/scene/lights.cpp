#include "metrolux/scene/lights.h"

#include "metrolux/scene/shape_builder.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

uint32_t add_quad_light(Scene& scene, Vec3 corner, Vec3 e1, Vec3 e2, Rgb Le, const std::string& name, bool two_sided,
                        Rgb kd) {
  const Vec3 n = cross(e1, e2);
  if (!(length(n) > 0) || !std::isfinite(length(n)))
    fail("{}: the quad light is degenerate (its edges are parallel or zero)", name);
  for (float c : {Le.r, Le.g, Le.b})
    if (!(c >= 0) || !std::isfinite(c))
      fail("{}: the radiance must be finite and >= 0 (got {},{},{})", name, Le.r, Le.g, Le.b);
  Material m;
  m.name = name;
  m.kd = kd;
  m.Le = Le;
  m.two_sided_emission = two_sided;
  TriangleMesh quad;
  quad.positions = {corner, corner + e1, corner + e1 + e2, corner + e2};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  quad.material_ids = {0, 0};
  const auto id = static_cast<uint32_t>(scene.materials.size());
  scene.mesh.append(quad, id);
  scene.materials.push_back(m);
  return id;
}

std::shared_ptr<const Environment> make_environment(const Scene& scene) {
  auto env = std::make_shared<Environment>();
  if (scene.sky_image) {
    *env = Environment(*scene.sky_image, scene.sky_rotate_deg, scene.sky_scale,
                       scene.sky_image_name.empty() ? scene.name : scene.sky_image_name);
  } else if (scene.sky) {
    const Rgb L = *scene.sky;
    for (float c : {L.r, L.g, L.b})
      if (!(c >= 0) || !std::isfinite(c)) fail("{}: sky radiance must be finite and >= 0", scene.name);
    *env = Environment(Image(1, 1, L), scene.sky_rotate_deg, scene.sky_scale, scene.name);
  }
  if (scene.sun) env->add_sun(*scene.sun, scene.name + ": sun");
  if (env->black())
    fail("{}: the sky {}is black: it lights nothing", scene.name,
         scene.sky_image ? fmt::format("image '{}' ", scene.sky_image_name) : std::string());
  return env;
}

bool add_sky_enclosure(Scene& scene, const std::vector<Vec3>& also_enclose) {
  if (!scene.has_sky() || scene.environment) return false;
  for (const auto& m : scene.materials)
    if (m.name == kSkyMaterialName && m.is_emissive() && !(max_component(m.kd) > 0)) return false;
  std::shared_ptr<const Environment> env = make_environment(scene);
  Bounds b = bounds_of(scene.mesh);
  for (Vec3 p : also_enclose) b.extend(p);
  if (b.empty()) fail("{}: cannot place a sky around an empty scene", scene.name);
  const Vec3 center = b.center();
  // Everything to enclose lies within `needed` of the centre; the faces (flat, inside the
  // vertex sphere) are pushed out to at least 1.05 * needed.
  const float needed = std::max(0.5f * b.diagonal(), 1e-6f * std::max(1.0f, max_abs_component(center)));
  shapes::MeshBuilder builder(false);
  builder.icosphere(Vec3{0, 0, 0}, 1.0f, 2, /*inward=*/true, [](Vec3) { return 0u; });
  TriangleMesh sphere = builder.take();
  float inradius = 1.0f;
  for (size_t t = 0; t < sphere.triangle_count(); ++t) {
    const Vec3 n = normalize(sphere.cross_normal(t));
    inradius = std::min(inradius, std::abs(dot(n, sphere.vertex(t, 0))));
  }
  const float radius = 1.05f * needed / inradius;
  for (Vec3& p : sphere.positions) p = center + p * radius;
  Material sky;
  sky.name = kSkyMaterialName;
  sky.kd = Rgb(0.0f);
  sky.ks = Rgb(0.0f);
  // What reports show; the enclosure emits env->radiance by direction (docs/DESIGN.md §2.6).
  sky.Le = env->mean_radiance();
  const auto id = static_cast<uint32_t>(scene.materials.size());
  scene.mesh.append(sphere, id);
  scene.materials.push_back(sky);
  scene.unsplit_materials.push_back(id);
  scene.environment = std::move(env);
  scene.sky_material = id;
  scene.sky_center = center;
  scene.sky_clear_radius = 1.025f * needed;
  return true;
}

bool has_emitter(const Scene& scene) {
  std::vector<bool> used(scene.materials.size(), false);
  for (uint32_t id : scene.mesh.material_ids)
    if (id < used.size()) used[id] = true;
  for (size_t m = 0; m < scene.materials.size(); ++m)
    if (used[m] && scene.materials[m].is_emissive()) return true;
  return false;
}

std::vector<std::string> emitters_facing_away(const Scene& scene) {
  const TriangleMesh& mesh = scene.mesh;
  const Bounds bounds = bounds_of(mesh);
  const float eps = 1e-5f * std::max(bounds.diagonal(), 1e-20f);
  // A linear function is largest at a corner of the box: if no corner of the scene's bounds is
  // in front of a plane, no vertex is (the vertex scan is then skipped).
  auto corner_in_front = [&](Vec3 p0, Vec3 side) {
    for (int c = 0; c < 8; ++c) {
      const Vec3 q{(c & 1) ? bounds.hi.x : bounds.lo.x, (c & 2) ? bounds.hi.y : bounds.lo.y,
                   (c & 4) ? bounds.hi.z : bounds.lo.z};
      if (dot(q - p0, side) > eps) return true;
    }
    return false;
  };
  std::vector<int> state(scene.materials.size(), -1);  // -1 not emitting, 0 facing away, 1 lights something
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const uint32_t id = mesh.material_ids[t];
    const Material& m = scene.materials[id];
    if (!m.is_emissive() || state[id] == 1) continue;
    state[id] = std::max(state[id], 0);
    const Vec3 cn = mesh.cross_normal(t);
    const float len = length(cn);
    if (!(len > 0)) continue;
    const Vec3 n = cn / len, p0 = mesh.vertex(t, 0);
    for (bool front : {true, false}) {
      if (!m.emits_from(front)) continue;
      const Vec3 side = front ? n : -n;
      if (!corner_in_front(p0, side)) continue;
      for (const Vec3& p : mesh.positions)
        if (dot(p - p0, side) > eps) {
          state[id] = 1;
          break;
        }
      if (state[id] == 1) break;
    }
  }
  std::vector<std::string> away;
  for (size_t id = 0; id < state.size(); ++id)
    if (state[id] == 0)
      away.push_back(scene.materials[id].name.empty() ? fmt::format("material {}", id) : scene.materials[id].name);
  return away;
}

std::string how_to_add_light() {
  return "add a light: --sky R,G,B for a uniform sky (e.g. --sky 1,1,1) or --sky FILE.exr|.hdr|.pfm for an "
         "environment image, --sun DX,DY,DZ,R,G,B[,DEG] for a sun, --light point:X,Y,Z,R,G,B or "
         "spot:X,Y,Z,DX,DY,DZ,R,G,B,OUTER[,INNER] for a point or spot light, --light "
         "CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B for a quad emitter (corner, two edges, radiance; it emits "
         "toward E1 x E2), or \"sky\" / \"emitters\" in a JSON scene";
}

void check_scene_lighting(const Scene& scene) {
  if (!has_emitter(scene) && !scene.has_sky() && scene.point_lights.empty())
    fail("{}: the scene has no emitter (no material with emission), so every image would be black; {}", scene.name,
         how_to_add_light());
  size_t emitting = 0;
  {
    std::vector<bool> used(scene.materials.size(), false);
    for (uint32_t id : scene.mesh.material_ids) used[id] = true;
    for (size_t m = 0; m < used.size(); ++m) emitting += used[m] && scene.materials[m].is_emissive();
  }
  const auto away = emitters_facing_away(scene);
  if (away.empty()) return;
  std::string names;
  for (const auto& n : away) names += (names.empty() ? "'" : ", '") + n + "'";
  if (away.size() == emitting && !scene.has_sky() && scene.point_lights.empty())
    fail(
        "{}: every emitter faces away from the rest of the scene ({}): no geometry lies in front of its emitting "
        "side, so its light reaches nothing. Reverse the quad's winding (swap its two edges), make it two-sided, or {}",
        scene.name, names, how_to_add_light());
  log::warn("{}: emitter {} faces away from the rest of the scene (no geometry in front of its emitting side)",
            scene.name, names);
}

}  // namespace metrolux
