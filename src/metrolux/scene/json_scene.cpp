#include "metrolux/scene/json_scene.h"

#include "metrolux/image/image.h"
#include "metrolux/scene/affine.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/scene/json_util.h"
#include "metrolux/scene/lights.h"
#include "metrolux/scene/load.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/scene/tungsten_scene.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <filesystem>

namespace metrolux {
namespace {

using namespace json_util;

void apply_override(Material& m, const json& o, const Where& w) {
  object(o, w);
  warn_unknown_keys(o, w, {"kd", "ks", "Le", "emission", "exponent", "two_sided_emission"});
  if (o.contains("kd")) m.kd = rgb(o["kd"], w / "kd");
  if (o.contains("ks")) m.ks = rgb(o["ks"], w / "ks");
  if (o.contains("emission")) m.Le = rgb(o["emission"], w / "emission");
  if (o.contains("Le")) m.Le = rgb(o["Le"], w / "Le");
  if (o.contains("exponent")) m.exponent = real_in(o["exponent"], w / "exponent", kExponentRange);
  if (o.contains("two_sided_emission"))
    m.two_sided_emission = boolean(o["two_sided_emission"], w / "two_sided_emission");
}

Affine parse_transform(const json& t, const Where& w) {
  object(t, w);
  warn_unknown_keys(t, w, {"translate", "scale", "rotate_deg", "matrix"});
  if (t.contains("matrix")) {
    if (t.contains("translate") || t.contains("scale") || t.contains("rotate_deg"))
      fail("{}: key '{}': \"matrix\" cannot be combined with translate/scale/rotate_deg", w.file, w.key);
    const json& a = t["matrix"];
    if (!a.is_array() || a.size() != 16) type_error(w / "matrix", "an array of 16 numbers", a);
    Affine m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m.m[r][c] = number(a[size_t(r * 4 + c)], w / "matrix");
    return m;
  }
  Affine xf;
  if (t.contains("translate")) xf = Affine::translate(vec3(t["translate"], w / "translate"));
  if (t.contains("rotate_deg")) {
    const json& r = t["rotate_deg"];
    if (!r.is_array() || r.size() != 4) type_error(w / "rotate_deg", "an array [axis_x, axis_y, axis_z, angle_deg]", r);
    Vec3 axis{real(r[0], w / "rotate_deg"), real(r[1], w / "rotate_deg"), real(r[2], w / "rotate_deg")};
    if (!(length(axis) > 0)) fail("{}: key '{}': rotation axis is zero", w.file, (w / "rotate_deg").key);
    xf = xf * Affine::rotate_deg(axis, number(r[3], w / "rotate_deg"));
  }
  if (t.contains("scale")) {
    Rgb s = rgb(t["scale"], w / "scale");
    xf = xf * Affine::scale({s.r, s.g, s.b});
  }
  return xf;
}

// {"type": "point", "position": [..], "intensity": I | [r,g,b]} or {"type": "spot", ...,
// "direction": [..], "outer_deg": 45, "inner_deg": 0} (scene/point_light.h; W/sr).
void add_point_emitter(Scene& scene, const json& e, const Where& w, bool spot) {
  warn_unknown_keys(e, w, {"type", "position", "intensity", "direction", "outer_deg", "inner_deg", "name"});
  for (const char* k : {"position", "intensity"})
    if (!e.contains(k)) fail("{}: key '{}': missing required key '{}'", w.file, w.key, k);
  PointLight light;
  light.name = e.contains("name") ? string(e["name"], w / "name") : w.key;
  light.position = vec3(e["position"], w / "position");
  light.intensity = rgb(e["intensity"], w / "intensity");
  light.spot = spot;
  if (spot) {
    if (!e.contains("direction")) fail("{}: key '{}': missing required key 'direction'", w.file, w.key);
    light.axis = vec3(e["direction"], w / "direction");
    if (e.contains("outer_deg")) light.outer_deg = real(e["outer_deg"], w / "outer_deg");
    if (e.contains("inner_deg")) light.inner_deg = real(e["inner_deg"], w / "inner_deg");
  }
  try {
    check_point_light(light);
  } catch (const Error& error) {
    fail("{}: key '{}': {}", w.file, w.key, error.what());
  }
  scene.point_lights.push_back(light);
}

void add_quad_emitter(Scene& scene, const json& e, const Where& w) {
  object(e, w);
  std::string type = e.contains("type") ? string(e["type"], w / "type") : "quad";
  if (type == "point" || type == "spot") return add_point_emitter(scene, e, w, type == "spot");
  warn_unknown_keys(e, w, {"type", "corner", "edge1", "edge2", "radiance", "two_sided", "kd", "name"});
  if (type != "quad")
    fail("{}: key '{}': unknown emitter type '{}' (\"quad\", \"point\" or \"spot\")", w.file, (w / "type").key, type);
  for (const char* k : {"corner", "edge1", "edge2", "radiance"})
    if (!e.contains(k)) fail("{}: key '{}': missing required key '{}'", w.file, w.key, k);
  Vec3 c = vec3(e["corner"], w / "corner"), e1 = vec3(e["edge1"], w / "edge1"), e2 = vec3(e["edge2"], w / "edge2");
  const std::string name = e.contains("name") ? string(e["name"], w / "name") : w.key;  // e.g. "emitters[0]"
  const Rgb kd = e.contains("kd") ? rgb(e["kd"], w / "kd") : Rgb(0.0f);
  const Rgb Le = rgb(e["radiance"], w / "radiance");
  const bool two_sided = e.contains("two_sided") && boolean(e["two_sided"], w / "two_sided");
  try {
    add_quad_light(scene, c, e1, e2, Le, name, two_sided, kd);
  } catch (const Error& error) {
    fail("{}: key '{}': {}", w.file, w.key, error.what());
  }
}

Camera parse_camera(const json& c, const Where& w) {
  object(c, w);
  warn_unknown_keys(c, w, {"eye", "target", "up", "fov", "width", "height"});
  Camera cam;
  if (!c.contains("eye") || !c.contains("target"))
    fail("{}: key '{}': camera needs \"eye\" and \"target\"", w.file, w.key);
  cam.eye = vec3(c["eye"], w / "eye");
  cam.target = vec3(c["target"], w / "target");
  if (c.contains("up")) cam.up = vec3(c["up"], w / "up");
  if (c.contains("fov")) cam.fov_y_deg = real_in(c["fov"], w / "fov", Camera::kFovRange);
  if (c.contains("width")) cam.width = int(integer_in(c["width"], w / "width", 1, Camera::kMaxImageSize));
  if (c.contains("height")) cam.height = int(integer_in(c["height"], w / "height", 1, Camera::kMaxImageSize));
  check_scene_camera(cam, w.file, w.key);
  return cam;
}

// The "render" block is kept as it is; the settings table (cli/settings.h) checks and applies it.
SceneSettings parse_render(const json& r, const Where& w) {
  object(r, w);
  SceneSettings s;
  s.values = r;
  s.file = w.file;
  return s;
}

// "sky": r | [r,g,b] | {"file": "sky.exr", "radiance": r | [r,g,b], "rotate_deg": 0, "scale": 1}
// (scene/environment.h; one of file or radiance).
void parse_sky(Scene& scene, const json& v, const Where& w) {
  if (!v.is_object()) {
    const Rgb L = rgb(v, w);
    if (!(L.r >= 0 && L.g >= 0 && L.b >= 0) || !(max_component(L) > 0))
      fail("{}: key '{}': the sky radiance must be >= 0 and not all zero", w.file, w.key);
    scene.sky = L;
    return;
  }
  warn_unknown_keys(v, w, {"file", "radiance", "rotate_deg", "scale"});
  if (v.contains("file") == v.contains("radiance"))
    fail("{}: key '{}': a sky object needs exactly one of \"file\" or \"radiance\"", w.file, w.key);
  if (v.contains("radiance")) {
    parse_sky(scene, v["radiance"], w / "radiance");
  } else {
    const std::string file = resolve_relative(w.file, string(v["file"], w / "file"));
    const std::string ext = lower_extension(file);
    if (ext != ".exr" && ext != ".hdr" && ext != ".pfm")
      fail("{}: key '{}': the sky image must be an equirectangular .exr, .hdr or .pfm (got '{}')", w.file,
           (w / "file").key, file);
    try {
      scene.sky_image = std::make_shared<const Image>(read_image(file));
    } catch (const Error& e) {
      fail("{}: key '{}': {}", w.file, (w / "file").key, e.what());
    }
    scene.sky_image_name = file;
  }
  if (v.contains("rotate_deg")) scene.sky_rotate_deg = real_in(v["rotate_deg"], w / "rotate_deg", {-360.0f, 360.0f});
  if (v.contains("scale")) scene.sky_scale = real_in(v["scale"], w / "scale", {0.0f, 1e12f, true, false});
}

// "sun": {"direction": [x,y,z] (toward the sun), "irradiance": E | [r,g,b], "diameter_deg": 0.53}.
void parse_sun(Scene& scene, const json& v, const Where& w) {
  object(v, w);
  warn_unknown_keys(v, w, {"direction", "irradiance", "diameter_deg"});
  if (!v.contains("direction") || !v.contains("irradiance"))
    fail("{}: key '{}': a sun needs \"direction\" (toward the sun) and \"irradiance\"", w.file, w.key);
  Sun sun;
  sun.toward = vec3(v["direction"], w / "direction");
  if (!(length(sun.toward) > 0)) fail("{}: key '{}': the direction is zero", w.file, (w / "direction").key);
  sun.irradiance = rgb(v["irradiance"], w / "irradiance");
  if (!(sun.irradiance.r >= 0 && sun.irradiance.g >= 0 && sun.irradiance.b >= 0) ||
      !(max_component(sun.irradiance) > 0))
    fail("{}: key '{}': the irradiance must be >= 0 and not all zero", w.file, (w / "irradiance").key);
  if (v.contains("diameter_deg"))
    sun.diameter_deg = real_in(v["diameter_deg"], w / "diameter_deg", {0.0f, 90.0f, true, false});
  scene.sun = sun;
}

// "portals": [[[x,y,z], [x,y,z], [x,y,z], [x,y,z]], ...]: each the four corners of a sky portal in
// order around it (scene/portal.h).
void parse_portals(Scene& scene, const json& v, const Where& w) {
  const json& list = array(v, w);
  for (size_t i = 0; i < list.size(); ++i) {
    const Where wi = w[i];
    const json& corners = array(list[i], wi);
    if (corners.size() != 4)
      fail("{}: key '{}': a portal is four corners [x,y,z] in order around it, got {}", w.file, wi.key, corners.size());
    std::array<Vec3, 4> c;
    for (size_t k = 0; k < 4; ++k) c[k] = vec3(corners[k], wi[k]);
    try {
      scene.portals.push_back(make_portal(c, fmt::format("{}: key '{}'", w.file, wi.key)));
    } catch (const Error& e) {
      fail("{}", e.what());
    }
  }
}

Scene load_metrolux_json(const std::string& path, const json& root) {
  Where top{path, ""};
  object(root, top);
  warn_unknown_keys(root, top, {"meshes", "materials", "emitters", "sky", "sun", "portals", "camera", "render"});
  Scene scene;
  scene.name = path;
  if (root.contains("meshes")) {
    const json& meshes = array(root["meshes"], top / "meshes");
    for (size_t i = 0; i < meshes.size(); ++i) {
      Where w = (top / "meshes")[i];
      const json& entry = object(meshes[i], w);
      warn_unknown_keys(entry, w, {"file", "builtin", "transform", "material"});
      Scene part;
      if (entry.contains("file") == entry.contains("builtin"))
        fail("{}: key '{}': a mesh needs exactly one of \"file\" or \"builtin\"", path, w.key);
      if (entry.contains("file")) {
        std::string file = resolve_relative(path, string(entry["file"], w / "file"));
        std::string ext = lower_extension(file);
        if (ext == ".json")
          fail("{}: key '{}': mesh file {} is a JSON scene (not allowed as a mesh)", path, w.key, file);
        try {
          part = load_mesh_file(file);
        } catch (const Error& e) {
          fail("{}: key '{}': {}", path, (w / "file").key, e.what());
        }
      } else {
        part = make_builtin_scene(string(entry["builtin"], w / "builtin"));
      }
      if (entry.contains("transform")) transform_mesh(part.mesh, parse_transform(entry["transform"], w / "transform"));
      if (root.contains("materials")) {
        const json& named = object(root["materials"], top / "materials");
        for (auto& m : part.materials)
          if (named.contains(m.name)) apply_override(m, named[m.name], top / "materials" / m.name);
      }
      if (entry.contains("material"))
        for (auto& m : part.materials) apply_override(m, entry["material"], w / "material");
      scene.mesh.append(part.mesh, uint32_t(scene.materials.size()));
      const int32_t texture_offset = scene.textures.append(part.textures);
      for (auto& m : part.materials) offset_texture_ids(m, texture_offset);
      scene.materials.insert(scene.materials.end(), part.materials.begin(), part.materials.end());
      if (part.sun && !scene.sun) scene.sun = part.sun;  // a glTF's lights
      for (PointLight light : part.point_lights) {
        if (entry.contains("transform")) {
          const Affine t = parse_transform(entry["transform"], w / "transform");
          light.position = t.point(light.position);
          light.axis = normalize(t.vector(light.axis));
        }
        scene.point_lights.push_back(light);
      }
    }
  }
  if (root.contains("materials")) {
    const json& named = object(root["materials"], top / "materials");
    for (const auto& item : named.items()) {
      bool used = std::any_of(scene.materials.begin(), scene.materials.end(),
                              [&](const Material& m) { return m.name == item.key(); });
      if (!used) log::warn("{}: materials.{}: no loaded material has this name; override ignored", path, item.key());
    }
  }
  if (root.contains("emitters")) {
    const json& emitters = array(root["emitters"], top / "emitters");
    for (size_t i = 0; i < emitters.size(); ++i) add_quad_emitter(scene, emitters[i], (top / "emitters")[i]);
  }
  if (root.contains("sky")) parse_sky(scene, root["sky"], top / "sky");
  if (root.contains("sun")) parse_sun(scene, root["sun"], top / "sun");
  if (root.contains("portals")) parse_portals(scene, root["portals"], top / "portals");
  if (root.contains("camera")) {
    scene.camera = parse_camera(root["camera"], top / "camera");
    scene.has_camera = true;
  }
  if (root.contains("render")) scene.settings = parse_render(root["render"], top / "render");
  if (scene.mesh.triangles.empty()) fail("{}: the scene has no meshes or emitters (empty mesh)", path);
  return scene;
}

}  // namespace

void apply_material_json(Material& m, const nlohmann::json& o, const std::string& where, const std::string& key) {
  apply_override(m, o, Where{where, key});
}

Scene load_json_scene(const std::string& path) {
  json root = parse_file(path);
  if (root.is_object() && root.contains("primitives") && root.contains("bsdfs")) return load_tungsten_scene(path, root);
  return load_metrolux_json(path, root);
}

}  // namespace metrolux
