#include "metrolux/scene/tungsten_scene.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/json_util.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/scene/obj_loader.h"
#include "metrolux/util/error.h"
#include "metrolux/util/image_claim.h"
#include "metrolux/util/log.h"

#include "metrolux/texture/texture_file.h"

#include <fmt/format.h>

#include <filesystem>
#include <map>

namespace metrolux {
namespace {

using namespace json_util;

// Grey normal-incidence reflectance (Rec. 709 luminance of F0) of Tungsten's named conductors.
float conductor_grey_f0(const std::string& metal) {
  static const std::map<std::string, Rgb> f0 = {
      {"Ag", {0.972f, 0.960f, 0.915f}}, {"Al", {0.913f, 0.922f, 0.924f}}, {"Au", {1.000f, 0.766f, 0.336f}},
      {"Cu", {0.955f, 0.638f, 0.538f}}, {"Cr", {0.549f, 0.556f, 0.554f}}, {"Fe", {0.562f, 0.565f, 0.578f}},
      {"Ni", {0.660f, 0.609f, 0.526f}}, {"Pt", {0.673f, 0.637f, 0.585f}}, {"Ti", {0.542f, 0.497f, 0.449f}},
      {"W", {0.504f, 0.498f, 0.478f}}};
  auto it = f0.find(metal);
  return it == f0.end() ? 0.8f : luminance(it->second);
}

float exponent_from_roughness(double roughness) {
  double alpha = roughness;
  double n = alpha > 0 ? 2.0 / (alpha * alpha) - 2.0 : 1e300;
  return float(std::clamp(n, 1.0, 10000.0));
}

}  // namespace

namespace tungsten {

// Tungsten's Fresnel::dielectricReflectance: unpolarised reflectance at incidence cosine cos_i
// for the index ratio eta (sin_t = eta sin_i; 1 under total internal reflection).
double dielectric_reflectance(double eta, double cos_i) {
  if (cos_i < 0) { eta = 1 / eta; cos_i = -cos_i; }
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
  // f_in: inside the coating, with total internal reflection; f_out: from the air.
  return plastic_diffuse_albedo(albedo, ior, absorption, diffuse_fresnel(ior), diffuse_fresnel(1.0 / ior));
}

Rgb plastic_diffuse_albedo(Rgb albedo, double ior, Rgb absorption, double f_in, double f_out) {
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

bool is_refractive(const std::string& bsdf_type) {
  return bsdf_type == "dielectric" || bsdf_type == "rough_dielectric" || bsdf_type == "thinsheet";
}

std::string bsdf_type(const json& b) {
  return b.is_object() && b.contains("type") && b["type"].is_string() ? b["type"].get<std::string>() : "lambert";
}

struct Importer {
  const std::string& path;
  Scene scene{};
  std::map<std::string, uint32_t> bsdf_ids{};
  std::map<std::string, std::string> bsdf_types{};
  size_t refractive_skipped = 0;

  // A bsdf's "albedo": a colour, or a bitmap texture (a file name, or {"file": ...}); then `file`
  // is the resolved path and `value` 1.
  struct Albedo {
    Rgb value{1.0f};
    std::string file;
  };
  Albedo albedo(const json& b, const Where& w) {
    if (!b.contains("albedo")) return {};
    const json& a = b["albedo"];
    if (a.is_string() || a.is_object()) {
      std::string tex = a.is_string() ? a.get<std::string>()
                                      : (a.contains("file") ? string(a["file"], w / "albedo" / "file") : "");
      if (tex.empty()) {
        log::warn("{}: {}: procedural albedo texture not supported; using 0.5 grey", path, w.key);
        return {Rgb(0.5f), ""};
      }
      std::string file = resolve_relative(path, tex);
      if (!std::filesystem::exists(file)) {
        log::warn("{}: {}: albedo texture {} not found; using 0.5 grey", path, w.key, file);
        return {Rgb(0.5f), ""};
      }
      try {  // decoded here once (the maps below reuse the file)
        texture(file, "", {});
      } catch (const Error& e) {
        log::warn("{}: {}: cannot decode albedo texture ({}); using 0.5 grey", path, w.key, e.what());
        return {Rgb(0.5f), ""};
      }
      return {Rgb(1.0f), file};
    }
    return {rgb(a, w / "albedo"), ""};
  }

  // The texture of `file` (sRGB colour), each texel mapped by `map` (named by `map_key` in the
  // set, so that two bsdfs with the same file and map share it).
  TextureRef texture(const std::string& file, const std::string& map_key, const TexelMap& map) {
    TextureRef ref;
    ref.id = scene.textures.get_or_add(file + "#" + map_key, [&] { return read_texture(file, TexelEncoding::srgb, false, map); });
    return ref;
  }

  // A texture's mean linear colour (the material's constant: texture/texture.h).
  Rgb mean(const TextureRef& ref) const { return scene.textures[ref.id].mean().rgb; }

  Material bsdf_to_material(const json& b, const Where& w, const std::string& name) {
    object(b, w);
    Material m;
    m.name = name;
    std::string type = b.contains("type") ? string(b["type"], w / "type") : "lambert";
    if (is_refractive(type)) return m;  // no albedo needed: the primitives are left out
    const Albedo albedo_of = albedo(b, w);
    const Rgb a = albedo_of.value;
    const bool textured = !albedo_of.file.empty();
    double roughness = b.contains("roughness") && b["roughness"].is_number() ? b["roughness"].get<double>() : 0.0;
    if (type == "lambert" || type == "oren_nayar") {
      m.kd = a;
      if (textured) {
        m.kd_map = texture(albedo_of.file, "", {});
        m.kd = mean(m.kd_map);
      }
    } else if (type == "plastic" || type == "rough_plastic") {
      // Tungsten's (rough) plastic is a diffuse substrate under a dielectric coat: the substrate
      // is reached through the coat's Fresnel transmission twice, diluted by 1/ior^2, and
      // re-reflected inside (PlasticBsdf / RoughPlasticBsdf); kd is that layer's albedo.
      double ior = b.contains("ior") ? number(b["ior"], w / "ior") : 1.5;
      if (!(ior > 1.0 && ior < 10.0)) fail("{}: key '{}': ior must be in (1, 10) (got {})", path, (w / "ior").key, ior);
      double thickness = b.contains("thickness") ? number(b["thickness"], w / "thickness") : 1.0;
      Rgb sigma_a = b.contains("sigma_a") ? rgb(b["sigma_a"], w / "sigma_a") : Rgb(0.0f);
      m.kd = tungsten::plastic_diffuse_albedo(a, ior, sigma_a * float(thickness));
      // The coat's own reflection: Fresnel grows towards grazing (0.04 at normal incidence for
      // ior 1.5, 0.092 averaged over the cosine-weighted hemisphere); the lobe gets the average,
      // so the material reflects the energy Tungsten's does in diffuse light.
      m.ks = Rgb(float(tungsten::diffuse_fresnel(1.0 / ior)));
      m.exponent = type == "plastic" ? 1000.0f : exponent_from_roughness(roughness);
      for (int c = 0; c < 3; ++c) m.kd[c] = std::min(m.kd[c], 1.0f - m.ks[c]);
      if (textured) {  // the same map applied to every texel of the albedo texture
        const Rgb ks = m.ks, absorption = sigma_a * float(thickness);
        const double f_in = tungsten::diffuse_fresnel(ior), f_out = tungsten::diffuse_fresnel(1.0 / ior);
        m.kd_map = texture(albedo_of.file, fmt::format("plastic {} {} {} {}", ior, absorption.r, absorption.g, absorption.b),
                           [ior, absorption, ks, f_in, f_out](Rgb texel) {
                             Rgb kd = tungsten::plastic_diffuse_albedo(texel, ior, absorption, f_in, f_out);
                             for (int c = 0; c < 3; ++c) kd[c] = std::min(kd[c], 1.0f - ks[c]);
                             return kd;
                           });
        m.kd = mean(m.kd_map);
      }
    } else if (type == "conductor" || type == "rough_conductor") {
      std::string metal = b.contains("material") && b["material"].is_string() ? b["material"].get<std::string>() : "";
      m.kd = Rgb(0.0f);
      m.ks = a * conductor_grey_f0(metal);
      if (textured) {
        m.ks_map = texture(albedo_of.file, "", {});
        m.ks = mean(m.ks_map) * conductor_grey_f0(metal);
      }
      m.exponent = type == "conductor" ? 1000.0f : exponent_from_roughness(roughness);
    } else if (is_refractive(type)) {
      // Only reached for a material no primitive is left out for (see refractive_primitive).
      m.kd = Rgb(0.0f);
    } else if (type == "null") {
      m.kd = Rgb(0.0f);
    } else {
      m.kd = Rgb(0.5f);
      log::warn("{}: bsdf '{}' has unsupported type '{}'; approximated as diffuse kd = 0.5", path, name, type);
    }
    return m;
  }

  // True (and counted) for a non-emitting primitive whose bsdf refracts: Metrolux has no
  // transmission, and a clear object left out is far closer to Tungsten's image than an opaque
  // one (an opaque glass lamp shade shadows the room under it).
  bool refractive_primitive(const json& p) {
    if (p.contains("emission") || !p.contains("bsdf")) return false;
    const json& b = p["bsdf"];
    std::string type;
    if (b.is_string()) {
      auto it = bsdf_types.find(b.get<std::string>());
      if (it == bsdf_types.end()) return false;  // unknown name: primitive_material reports it
      type = it->second;
    } else {
      type = bsdf_type(b);
    }
    if (!is_refractive(type)) return false;
    ++refractive_skipped;
    return true;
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
      fail("{}: key '{}': mesh file {} is not an OBJ (only .obj / .wo3 with an .obj beside it)", path,
           (w / "file").key, file);
    bool smooth = p.contains("smooth") && boolean(p["smooth"], w / "smooth");
    Scene part = load_obj(file, ObjLoadOptions{.use_mtl = false, .keep_normals = smooth});
    uint32_t mid = primitive_material(p, w);
    part.mesh.material_ids.assign(part.mesh.triangles.size(), 0);
    transform_mesh(part.mesh, transform(p, w));
    scene.mesh.append(part.mesh, mid);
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
    imp.bsdf_types[name] = bsdf_type(bsdfs[i]);
  }
  const json& prims = array(root["primitives"], top / "primitives");
  size_t skipped = 0;
  for (size_t i = 0; i < prims.size(); ++i) {
    Where w = (top / "primitives")[i];
    const json& p = object(prims[i], w);
    std::string type = p.contains("type") ? string(p["type"], w / "type") : "";
    if ((type == "mesh" || type == "quad") && imp.refractive_primitive(p)) continue;
    if (type == "mesh") {
      imp.mesh_primitive(p, w);
    } else if (type == "quad") {
      imp.quad_primitive(p, w);
    } else {
      ++skipped;
      log::warn("{}: {}: primitive type '{}' is not supported; skipped", path, w.key, type);
    }
  }
  if (root.contains("camera")) imp.camera(root["camera"], top / "camera");
  if (imp.refractive_skipped > 0)
    log::warn("{}: {} primitives with a refractive bsdf (dielectric, rough_dielectric, thinsheet) left out: "
              "Metrolux has no transmission, and clear objects are closer to absent than to opaque",
              path, imp.refractive_skipped);
  if (imp.scene.mesh.triangles.empty()) fail("{}: Tungsten scene has no triangles (empty mesh)", path);
  log::info("{}: imported Tungsten scene: {} primitives ({} skipped), {} triangles, {} bsdfs", path, prims.size(),
            skipped, imp.scene.mesh.triangle_count(), bsdfs.size());
  return std::move(imp.scene);
}

}  // namespace metrolux
