#include "metrolux/scene/tungsten_scene.h"

#include "metrolux/material/conductors.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/image/image.h"
#include "metrolux/scene/affine.h"
#include "metrolux/scene/json_util.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/scene/obj_loader.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include "metrolux/texture/texture_file.h"

#include <filesystem>
#include <map>

namespace metrolux {
namespace {

using namespace json_util;

}  // namespace

namespace tungsten {

// Tungsten's Fresnel::dielectricReflectance: unpolarised reflectance at incidence cosine cos_i
// for the index ratio eta (sin_t = eta sin_i; 1 under total internal reflection).
double dielectric_reflectance(double eta, double cos_i) {
  if (cos_i < 0) {
    eta = 1 / eta;
    cos_i = -cos_i;
  }
  double sin_t2 = eta * eta * (1 - cos_i * cos_i);
  if (sin_t2 > 1) return 1;
  double cos_t = std::sqrt(std::max(1 - sin_t2, 0.0));
  double rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t), rp = (eta * cos_t - cos_i) / (eta * cos_t + cos_i);
  return 0.5 * (rs * rs + rp * rp);
}

// Cosine-weighted hemispherical mean of dielectric_reflectance(eta, .): the integral over
// mu^2 in [0, 1] (trapezoid rule on 4096 steps, as Tungsten's computeDiffuseFresnel).
double diffuse_fresnel(double eta) {
  const int n = 4096;
  double sum = 0, fb = dielectric_reflectance(eta, 0.0);
  for (int i = 1; i <= n; ++i) {
    double fa = dielectric_reflectance(eta, std::sqrt(double(i) / n));
    sum += 0.5 * (fa + fb) / n;
    fb = fa;
  }
  return sum;
}

Rgb plastic_diffuse_albedo(Rgb albedo, double ior, Rgb absorption) {
  const double f_in = diffuse_fresnel(ior);         // inside the coating, with total internal reflection
  const double f_out = diffuse_fresnel(1.0 / ior);  // from the air
  const double through = (1 - f_out) * (1 - f_out) / (ior * ior);
  Rgb kd;
  for (int c = 0; c < 3; ++c) {
    double a = std::clamp(double(albedo[c]), 0.0, 1.0);
    kd[c] = float(through * a / (1 - a * f_in) * std::exp(-2.0 * std::max(double(absorption[c]), 0.0)));
  }
  return kd;
}

}  // namespace tungsten

namespace {

// The exact material (material/bsdf.h) of a Tungsten bsdf of type `type` and albedo a; false if
// the type has none (the caller warns). The solver's Phong fit of it is made at load
// (scene/load.cpp, material/phong_fit.h).
bool tungsten_exact_bsdf(const std::string& path, const json& b, const Where& w, const std::string& type, Rgb a,
                         BsdfParams& p) {
  auto num = [&](const char* key, double fallback) { return b.contains(key) ? number(b[key], w / key) : fallback; };
  const bool rough = type.rfind("rough_", 0) == 0;
  if (rough) {
    const std::string dist = b.contains("distribution") ? string(b["distribution"], w / "distribution") : "ggx";
    if (dist != "ggx")
      log::warn("{}: {}: microfacet distribution '{}' imported as GGX of the same roughness", path, w.key, dist);
    const double roughness = num("roughness", 0.1);
    if (!(roughness >= 0 && roughness <= 1))
      fail("{}: key '{}': roughness must be in [0, 1] (got {})", path, (w / "roughness").key, roughness);
    p.alpha = std::max(float(roughness), kMinMicrofacetAlpha);  // Tungsten's GGX alpha = roughness
  }
  auto ior = [&](double fallback) {
    const double v = num("ior", fallback);
    if (!(v > 1.0 && v < 10.0)) fail("{}: key '{}': ior must be in (1, 10) (got {})", path, (w / "ior").key, v);
    return float(v);
  };
  p.albedo = a;
  if (type == "lambert" || type == "oren_nayar") {
    p.type = BsdfType::lambert;
  } else if (type == "plastic" || type == "rough_plastic") {
    p.type = BsdfType::coated_diffuse;
    p.ior = ior(1.5);
    const Rgb sigma_a = b.contains("sigma_a") ? rgb(b["sigma_a"], w / "sigma_a") : Rgb(0.0f);
    p.coat_absorption = sigma_a * float(num("thickness", 1.0));
  } else if (type == "conductor" || type == "rough_conductor" || type == "mirror") {
    p.type = BsdfType::conductor;
    if (type == "mirror") {
      p.eta = Rgb(0.0f), p.k = Rgb(1e4f);  // F = 1 at every angle
    } else if (b.contains("eta") && b.contains("k")) {
      p.eta = rgb(b["eta"], w / "eta"), p.k = rgb(b["k"], w / "k");
    } else {
      const std::string metal = b.contains("material") ? string(b["material"], w / "material") : "Cu";
      const std::optional<ComplexIor> c = named_conductor(metal);
      if (!c)
        log::warn("{}: {}: unknown conductor '{}' (known: {}); using Cu", path, w.key, metal, named_conductor_list());
      const ComplexIor v = c.value_or(*named_conductor("Cu"));
      p.eta = v.eta, p.k = v.k;
    }
  } else if (type == "dielectric" || type == "rough_dielectric") {
    p.type = BsdfType::dielectric;
    p.ior = ior(1.5);
    p.transmittance = a;  // Tungsten's dielectric albedo tints both lobes
    if (b.contains("enable_refraction") && !boolean(b["enable_refraction"], w / "enable_refraction"))
      log::warn("{}: {}: enable_refraction false is not supported; the dielectric refracts", path, w.key);
  } else if (type == "thinsheet") {
    p.type = BsdfType::thin_dielectric;
    p.ior = ior(1.5);
    p.transmittance = a;  // Tungsten's thin sheet albedo tints both lobes
    if (b.contains("enable_interference") && boolean(b["enable_interference"], w / "enable_interference"))
      log::warn("{}: {}: thin-film interference is not supported; a plain thin sheet", path, w.key);
  } else {
    return false;
  }
  return true;
}

struct Importer {
  const std::string& path;
  Scene scene{};
  std::map<std::string, uint32_t> bsdf_ids{};

  // A bsdf's "albedo": a colour, or a bitmap texture (a file name, or {"file": ...}); then `map`
  // is the decoded texture and `value` 1.
  struct Albedo {
    Rgb value{1.0f};
    TextureRef map{};
  };
  Albedo albedo(const json& b, const Where& w) {
    if (!b.contains("albedo")) return {};
    const json& a = b["albedo"];
    if (a.is_string() || a.is_object()) {
      std::string tex =
          a.is_string() ? a.get<std::string>() : (a.contains("file") ? string(a["file"], w / "albedo" / "file") : "");
      if (tex.empty()) {
        log::warn("{}: {}: procedural albedo texture not supported; using 0.5 grey", path, w.key);
        return {Rgb(0.5f), {}};
      }
      std::string file = resolve_relative(path, tex);
      if (!std::filesystem::exists(file)) {
        log::warn("{}: {}: albedo texture {} not found; using 0.5 grey", path, w.key, file);
        return {Rgb(0.5f), {}};
      }
      try {
        return {Rgb(1.0f), texture(file, "", {})};
      } catch (const Error& e) {
        log::warn("{}: {}: cannot decode albedo texture ({}); using 0.5 grey", path, w.key, e.what());
        return {Rgb(0.5f), {}};
      }
    }
    return {rgb(a, w / "albedo"), {}};
  }

  // The texture of `file` (in `encoding`: sRGB colour unless told), each texel mapped by `map`
  // (named by `map_key` in the set, so that two bsdfs with the same file and map share it).
  TextureRef texture(const std::string& file, const std::string& map_key, const TexelMap& map,
                     TexelEncoding encoding = TexelEncoding::srgb) {
    TextureRef ref;
    ref.id = scene.textures.get_or_add(file + "#" + map_key, [&] { return read_texture(file, encoding, false, map); });
    return ref;
  }

  // Tungsten's `transparency` bsdf: its `base` bsdf (a name of an earlier bsdf, or an object)
  // with `alpha` (a number or a bitmap, the mean of its channels: Tungsten's REQUEST_AVERAGE,
  // read linear) the probability that a ray stops there: Tungsten's forward lobe of weight
  // 1 - alpha is AlphaMode::blend (docs/DESIGN.md §2.8).
  Material transparency_to_material(const json& b, const Where& w, const std::string& name) {
    if (!b.contains("base")) fail("{}: key '{}': a transparency bsdf needs a \"base\" bsdf", path, w.key);
    const json& base = b["base"];
    Material m;
    if (base.is_string()) {
      auto it = bsdf_ids.find(base.get<std::string>());
      if (it == bsdf_ids.end())
        fail("{}: key '{}': unknown bsdf '{}' (a base must be defined before it is used)", path, (w / "base").key,
             base.get<std::string>());
      m = scene.materials[it->second];
    } else {
      m = bsdf_to_material(base, w / "base", name + "/base");
    }
    m.name = name;
    m.alpha_mode = AlphaMode::blend;
    if (!b.contains("alpha")) return m;  // Tungsten's default opacity is 1
    const json& a = b["alpha"];
    if (a.is_number()) {
      m.alpha = float(std::clamp(number(a, w / "alpha"), 0.0, 1.0));
      return m;
    }
    const std::string tex = a.is_string()
                                ? a.get<std::string>()
                                : (a.is_object() && a.contains("file") ? string(a["file"], w / "alpha" / "file") : "");
    if (tex.empty()) fail("{}: key '{}': alpha must be a number or a bitmap file", path, (w / "alpha").key);
    const std::string file = resolve_relative(path, tex);
    try {
      m.alpha_map = texture(
          file, "average", [](Rgb c) { return Rgb((c.r + c.g + c.b) / 3.0f); }, TexelEncoding::linear);
    } catch (const Error& e) {
      log::warn("{}: {}: cannot use alpha texture {} ({}); the material is opaque", path, w.key, file, e.what());
      m.alpha_mode = AlphaMode::opaque;
    }
    return m;
  }

  // A texture's mean linear colour (the material's constant: texture/texture.h).
  Rgb mean(const TextureRef& ref) const { return scene.textures[ref.id].mean().rgb; }

  Material bsdf_to_material(const json& b, const Where& w, const std::string& name) {
    object(b, w);
    Material m;
    m.name = name;
    std::string type = b.contains("type") ? string(b["type"], w / "type") : "lambert";
    if (type == "transparency") return transparency_to_material(b, w, name);
    const Albedo albedo_of = albedo(b, w);
    // A textured albedo: the exact material's albedo is the texture's mean and the texture its
    // kd_map (texture/texture.h: the parameter at a point is the constant times texel / mean).
    const TextureRef albedo_map = albedo_of.map;
    const Rgb a = albedo_map.valid() ? mean(albedo_map) : albedo_of.value;
    if (type == "null") {
      m.kd = Rgb(0.0f);
    } else if (tungsten_exact_bsdf(path, b, w, type, a, m.bsdf)) {
      m.kd = a;                  // replaced by the exact material's Phong fit at load (scene/load.cpp)
      if (albedo_map.valid()) {  // a conductor's fit is all ks: the map tints that too
        m.kd_map = albedo_map;
        if (m.bsdf.type == BsdfType::conductor) m.ks_map = albedo_map;
      }
    } else {
      m.kd = Rgb(0.5f);
      log::warn("{}: bsdf '{}' has unsupported type '{}'; approximated as diffuse kd = 0.5", path, name, type);
    }
    return m;
  }

  uint32_t add_material(Material m) {
    scene.materials.push_back(std::move(m));
    return uint32_t(scene.materials.size() - 1);
  }

  // Material id for a primitive: its bsdf (by name or inline) plus its emission. Emissive
  // primitives get their own copy of the material.
  uint32_t primitive_material(const json& p, const Where& w) {
    std::optional<Rgb> emission;
    if (p.contains("emission")) emission = rgb(p["emission"], w / "emission");
    uint32_t id;
    if (!p.contains("bsdf")) {
      id = add_material(default_material());
    } else if (p["bsdf"].is_string()) {
      std::string name = p["bsdf"].get<std::string>();
      auto it = bsdf_ids.find(name);
      if (it == bsdf_ids.end()) fail("{}: key '{}': unknown bsdf '{}'", path, (w / "bsdf").key, name);
      if (!emission) return it->second;
      id = add_material(scene.materials[it->second]);
    } else {
      id = add_material(bsdf_to_material(p["bsdf"], w / "bsdf", "primitive" + w.key));
    }
    if (emission) {
      scene.materials[id].Le = *emission;
      scene.materials[id].name += "+emission";
    }
    return id;
  }

  Affine transform(const json& p, const Where& w) {
    if (!p.contains("transform")) return Affine{};
    const json& t = p["transform"];
    Where tw = w / "transform";
    if (t.is_array()) {  // 16 numbers, row-major
      if (t.size() != 16) type_error(tw, "an object or an array of 16 numbers", t);
      Affine a;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[r][c] = number(t[size_t(r * 4 + c)], tw);
      return a;
    }
    object(t, tw);
    Affine xf;
    if (t.contains("position")) xf = Affine::translate(vec3(t["position"], tw / "position"));
    if (t.contains("rotation")) {  // Tungsten Mat4f::rotYXZ: R = Ry * Rx * Rz
      Vec3 r = vec3(t["rotation"], tw / "rotation");
      xf = xf * Affine::rotate_deg({0, 1, 0}, r.y) * Affine::rotate_deg({1, 0, 0}, r.x) *
           Affine::rotate_deg({0, 0, 1}, r.z);
    }
    if (t.contains("scale")) {
      Rgb s = rgb(t["scale"], tw / "scale");
      xf = xf * Affine::scale({s.r, s.g, s.b});
    }
    return xf;
  }

  void mesh_primitive(const json& p, const Where& w) {
    if (!p.contains("file")) fail("{}: key '{}': mesh primitive has no \"file\"", path, w.key);
    std::string file = resolve_relative(path, string(p["file"], w / "file"));
    if (lower_extension(file) == ".wo3") file = std::filesystem::path(file).replace_extension(".obj").string();
    if (lower_extension(file) != ".obj")
      fail("{}: key '{}': mesh file {} is not an OBJ (only .obj / .wo3 with an .obj beside it)", path, (w / "file").key,
           file);
    bool smooth = p.contains("smooth") && boolean(p["smooth"], w / "smooth");
    Scene part = load_obj(file, ObjLoadOptions{.use_mtl = false, .keep_normals = smooth});
    uint32_t mid = primitive_material(p, w);
    part.mesh.material_ids.assign(part.mesh.triangles.size(), 0);
    transform_mesh(part.mesh, transform(p, w));
    scene.mesh.append(part.mesh, mid);
  }

  // "infinite_sphere": the sky (docs/DESIGN.md §2.6), its "emission" an image file (.exr, .hdr,
  // .pfm; laid out as Metrolux's equirectangular images) or a radiance; a "transform" whose
  // "rotation" is [0, ry, 0] (degrees) turns it about +Y. Other rotations are ignored (warned).
  void infinite_sphere(const json& p, const Where& w) {
    if (!p.contains("emission")) {
      log::warn("{}: {}: infinite_sphere without emission; skipped", path, w.key);
      return;
    }
    const json& e = p["emission"];
    if (e.is_string()) {
      const std::string file = resolve_relative(path, string(e, w / "emission"));
      try {
        scene.sky_image = std::make_shared<const Image>(read_image(file));
      } catch (const Error& err) {
        fail("{}: key '{}': {}", path, (w / "emission").key, err.what());
      }
      scene.sky_image_name = file;
    } else {
      const Rgb L = rgb(e, w / "emission");
      if (!(L.r >= 0 && L.g >= 0 && L.b >= 0) || !(max_component(L) > 0))
        fail("{}: key '{}': the sky radiance must be >= 0 and not all zero", path, (w / "emission").key);
      scene.sky = L;
    }
    if (p.contains("transform") && p["transform"].is_object() && p["transform"].contains("rotation")) {
      const Vec3 r = vec3(p["transform"]["rotation"], w / "transform" / "rotation");
      if (r.x != 0 || r.z != 0)
        log::warn("{}: {}: only the rotation about Y of an infinite_sphere is used", path, w.key);
      scene.sky_rotate_deg = r.y;
    }
  }

  void quad_primitive(const json& p, const Where& w) {
    TriangleMesh quad;
    // Tungsten's unit quad; corners ordered so that the winding normal is local +y (its
    // emitting side).
    quad.positions = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0.5f, 0, 0.5f}, {-0.5f, 0, 0.5f}};
    quad.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};  // Tungsten's (x + 1/2, z + 1/2), v flipped (math/vec.h)
    quad.triangles = {{0, 2, 1}, {0, 3, 2}};
    quad.material_ids = {0, 0};
    transform_mesh(quad, transform(p, w));
    scene.mesh.append(quad, primitive_material(p, w));
  }

  void camera(const json& c, const Where& w) {
    object(c, w);
    Camera cam;
    if (c.contains("resolution")) {
      const json& r = c["resolution"];
      if (r.is_number()) {
        cam.width = cam.height = int(integer_in(r, w / "resolution", 1, Camera::kMaxImageSize));
      } else {
        if (!r.is_array() || r.size() != 2) type_error(w / "resolution", "a number or [width, height]", r);
        cam.width = int(integer_in(r[0], w / "resolution", 1, Camera::kMaxImageSize));
        cam.height = int(integer_in(r[1], w / "resolution", 1, Camera::kMaxImageSize));
      }
    }
    // The horizontal field of view, degrees, in the same open range as ours.
    const double fov_x = c.contains("fov") ? real_in(c["fov"], w / "fov", Camera::kFovRange) : 60.0;
    // Tungsten's fov spans the image width; ours is vertical.
    double t = std::tan(0.5 * fov_x * std::numbers::pi / 180.0) * double(cam.height) / double(cam.width);
    cam.fov_y_deg = float(2.0 * std::atan(t) * 180.0 / std::numbers::pi);
    if (c.contains("transform")) {
      const json& t2 = object(c["transform"], w / "transform");
      if (t2.contains("position")) cam.eye = vec3(t2["position"], w / "transform" / "position");
      if (t2.contains("look_at")) cam.target = vec3(t2["look_at"], w / "transform" / "look_at");
      if (t2.contains("up")) cam.up = vec3(t2["up"], w / "transform" / "up");
    }
    if (c.contains("type") && c["type"].is_string() && c["type"].get<std::string>() != "pinhole")
      log::warn("{}: camera type '{}' imported as a pinhole camera", path, c["type"].get<std::string>());
    check_scene_camera(cam, path, w.key);
    scene.camera = cam;
    scene.has_camera = true;
  }
};

}  // namespace

Scene load_tungsten_scene(const std::string& path, const json& root) {
  Importer imp{path};
  imp.scene.name = path;
  Where top{path, ""};
  const json& bsdfs = array(root["bsdfs"], top / "bsdfs");
  for (size_t i = 0; i < bsdfs.size(); ++i) {
    Where w = (top / "bsdfs")[i];
    object(bsdfs[i], w);
    std::string name = bsdfs[i].contains("name") ? string(bsdfs[i]["name"], w / "name") : "bsdf" + std::to_string(i);
    imp.bsdf_ids[name] = imp.add_material(imp.bsdf_to_material(bsdfs[i], w, name));
  }
  const json& prims = array(root["primitives"], top / "primitives");
  size_t skipped = 0;
  for (size_t i = 0; i < prims.size(); ++i) {
    Where w = (top / "primitives")[i];
    const json& p = object(prims[i], w);
    std::string type = p.contains("type") ? string(p["type"], w / "type") : "";
    if (type == "mesh") {
      imp.mesh_primitive(p, w);
    } else if (type == "quad") {
      imp.quad_primitive(p, w);
    } else if (type == "infinite_sphere") {
      imp.infinite_sphere(p, w);
    } else {
      ++skipped;
      log::warn("{}: {}: primitive type '{}' is not supported; skipped", path, w.key, type);
    }
  }
  if (root.contains("camera")) imp.camera(root["camera"], top / "camera");
  if (imp.scene.mesh.triangles.empty()) fail("{}: Tungsten scene has no triangles (empty mesh)", path);
  log::info("{}: imported Tungsten scene: {} primitives ({} skipped), {} triangles, {} bsdfs", path, prims.size(),
            skipped, imp.scene.mesh.triangle_count(), bsdfs.size());
  return std::move(imp.scene);
}

}  // namespace metrolux
