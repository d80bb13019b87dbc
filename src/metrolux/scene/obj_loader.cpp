#include "metrolux/scene/obj_loader.h"

#include "metrolux/scene/loader_util.h"
#include "metrolux/texture/texture_file.h"
#include "metrolux/scene/obj_check.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <tiny_obj_loader.h>

#include <cctype>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

namespace metrolux {
namespace {

Rgb rgb(const tinyobj::real_t* v) { return {float(v[0]), float(v[1]), float(v[2])}; }

// The exact material of a refractive MTL illum model (4, 6, 7, 9): a smooth dielectric of index
// Ni (1.5 if Ni <= 1, with a warning), its reflection untinted (Fresnel), its transmitted lobe
// tinted by 1 - Tf: Tf read as G3D reads it (ArticulatedModel's OBJ import sets transmissive =
// white - Tf for these illum models), the convention McGuire's archive is written in (its glass
// and water have Tf 0.1: clear); white if 1 - Tf is black (an exporter's default Tf 1 1 1).
// False for the other illum models, which stay the paper's modified Phong.
bool obj_exact_bsdf(const tinyobj::material_t& mtl, const std::string& where, BsdfParams& p) {
  const bool refractive = mtl.illum == 4 || mtl.illum == 6 || mtl.illum == 7 || mtl.illum == 9;
  if (!refractive) return false;
  p.type = BsdfType::dielectric;
  p.alpha = 0.0f;
  p.ior = float(mtl.ior);
  if (!(p.ior > 1.0f && p.ior < 10.0f)) {
    log::warn("{}: material '{}' (illum {}) has Ni {}; refracting with index 1.5", where, mtl.name, mtl.illum, mtl.ior);
    p.ior = 1.5f;
  }
  const Rgb tf = rgb(mtl.transmittance);
  Rgb t;
  for (int c = 0; c < 3; ++c) t[c] = std::clamp(1.0f - tf[c], 0.0f, 1.0f);
  p.transmittance = max_component(t) > 0 && is_finite(t) ? t : Rgb(1.0f);
  return true;
}

// A texture named in the MTL (relative to the OBJ's folder), decoded into the scene's set; an
// option -clamp on gives Wrap::clamp, -s scales and -o offsets the coordinates.
TextureRef mtl_texture(Scene& scene, const std::string& dir, const std::string& name,
                       const tinyobj::texture_option_t& opt, TexelEncoding encoding, const std::string& where) {
  TextureRef ref;
  if (name.empty()) return ref;
  std::string file = name;
  for (char& c : file)
    if (c == '\\') c = '/';
  if (!std::filesystem::path(file).is_absolute()) file = (std::filesystem::path(dir) / file).string();
  if (!std::filesystem::exists(file)) {
    log::warn("{}: texture {} not found; the material uses its constant colour", where, file);
    return ref;
  }
  const std::string key = file + (encoding == TexelEncoding::srgb ? "#srgb" : "#linear");
  try {
    ref.id = scene.textures.get_or_add(key, [&] { return read_texture(file, encoding); });
  } catch (const Error& e) {
    log::warn("{}: cannot decode texture ({}); the material uses its constant colour", where, e.what());
    return TextureRef{};
  }
  ref.wrap_u = ref.wrap_v = opt.clamp ? Wrap::clamp : Wrap::repeat;
  // OBJ's v points up, the texture's rows down (math/vec.h): the loader stores 1 - vt, so an
  // offset o and scale s of the MTL act on v as 1 - (s (1 - v') + o).
  ref.transform.m[0][0] = float(opt.scale[0]);
  ref.transform.m[0][2] = float(opt.origin_offset[0]);
  ref.transform.m[1][1] = float(opt.scale[1]);
  ref.transform.m[1][2] = 1.0f - float(opt.scale[1]) - float(opt.origin_offset[1]);
  return ref;
}

Material mtl_to_material(const tinyobj::material_t& mtl, const std::string& where, Scene& scene,
                         const std::string& dir) {
  Material m;
  m.name = mtl.name;
  m.kd = rgb(mtl.diffuse);
  m.ks = rgb(mtl.specular);
  m.exponent = std::clamp(float(mtl.shininess), 0.0f, 10000.0f);
  m.Le = rgb(mtl.emission);
  Rgb ka = rgb(mtl.ambient);
  if (!m.is_emissive() && max_component(ka) > 1.0f) {
    m.Le = ka;
    log::info("{}: material '{}' has Ka {} {} {} > 1 and no Ke; treating Ka as emission Le (embree convention)", where,
              m.name, ka.r, ka.g, ka.b);
  }
  if (mtl.illum == 0 || mtl.illum == 1) m.ks = Rgb(0.0f);
  // Textures replace the constant colour (as Blender's and Cycles' OBJ import do); map_Ke scales Ke
  // (or 1 if Ke is black); map_d is an alpha mask (cutoff 0.5).
  const std::string at = where + ": material '" + mtl.name + "'";
  // The constants become the textures' means (texture/texture.h: the parameter at a point is the
  // constant times texel / mean).
  auto mean = [&](const TextureRef& ref) { return scene.textures[ref.id].mean().rgb; };
  m.kd_map = mtl_texture(scene, dir, mtl.diffuse_texname, mtl.diffuse_texopt, TexelEncoding::srgb, at);
  if (m.kd_map.valid()) m.kd = mean(m.kd_map);
  if (!(mtl.illum == 0 || mtl.illum == 1)) {
    m.ks_map = mtl_texture(scene, dir, mtl.specular_texname, mtl.specular_texopt, TexelEncoding::srgb, at);
    if (m.ks_map.valid()) m.ks = mean(m.ks_map);
  }
  m.Le_map = mtl_texture(scene, dir, mtl.emissive_texname, mtl.emissive_texopt, TexelEncoding::srgb, at);
  if (m.Le_map.valid()) m.Le = (m.is_emissive() ? m.Le : Rgb(1.0f)) * mean(m.Le_map);
  m.alpha_map = mtl_texture(scene, dir, mtl.alpha_texname, mtl.alpha_texopt, TexelEncoding::linear, at);
  if (m.alpha_map.valid()) {
    m.alpha_mode = AlphaMode::mask;
    m.alpha_cutoff = 0.5f;
  }
  if (obj_exact_bsdf(mtl, where, m.bsdf)) {
    log::info("{}: material '{}' (illum {}) is glass: a smooth dielectric of index {}, transmission {} {} {}", where,
              m.name, mtl.illum, m.bsdf.ior, m.bsdf.transmittance.r, m.bsdf.transmittance.g, m.bsdf.transmittance.b);
  } else if (mtl.dissolve < 1.0f && !m.alpha_map.valid()) {
    log::warn(
        "{}: material '{}' is partly transparent (d {}); not supported, rendered opaque with kd={} {} {}, "
        "ks={} {} {}",
        where, m.name, mtl.dissolve, m.kd.r, m.kd.g, m.kd.b, m.ks.r, m.ks.g, m.ks.b);
  }
  return m;
}

// Names listed on `mtllib` lines of the OBJ (read only when tinyobjloader reports that a material
// file could not be loaded, to name it in the error).
std::vector<std::string> mtllib_names(const std::string& bytes) {
  std::vector<std::string> names;
  std::istringstream in(bytes);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    if (ls >> key && key == "mtllib")
      for (std::string name; ls >> name;) names.push_back(name);
  }
  return names;
}

// Material libraries read through util/input_file.h (never a FIFO or a device, capped), each
// failure kept to be named in the error.
class SafeMtlReader : public tinyobj::MaterialReader {
 public:
  explicit SafeMtlReader(std::string dir) : dir_(std::move(dir)) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials, std::map<std::string, int>* map,
                  std::string* warn, std::string* err) override {
    std::string text;
    try {
      text = read_input_file(dir_ + name, "MTL file", kMaxMtlBytes);
    } catch (const Error& e) {
      failures.emplace_back(e.what());
      return false;
    }
    std::istringstream in(text);
    tinyobj::LoadMtl(map, materials, &in, warn, err);
    return true;
  }
  std::vector<std::string> failures;

 private:
  static constexpr uint64_t kMaxMtlBytes = uint64_t(1) << 28;
  std::string dir_;
};

}  // namespace

Scene load_obj(const std::string& path, const ObjLoadOptions& options) {
  // The bytes are read once, checked (scene/obj_check.h) and parsed from memory.
  const std::string bytes = read_file_bytes(path, "OBJ file");
  const ObjScan scan = check_obj(path, bytes);
  std::string mtl_dir = std::filesystem::path(path).parent_path().string();
  if (!mtl_dir.empty()) mtl_dir += "/";
  SafeMtlReader mtl_reader(mtl_dir);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warning, error;
  std::istringstream obj_stream(bytes);
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, &obj_stream,
                                   options.use_mtl ? &mtl_reader : nullptr, /*triangulate=*/true,
                                   /*default_vcols_fallback=*/false);
  if (!ok) fail("{}: cannot parse OBJ (malformed): {}", path, error);
  if (options.use_mtl && warning.find("Failed to load material file") != std::string::npos) {
    for (const auto& f : mtl_reader.failures)
      if (f.find("not found") == std::string::npos) fail("{}: material library: {}", path, f);
    std::string listed;
    for (const auto& n : mtllib_names(bytes)) listed += (listed.empty() ? "" : ", ") + n;
    fail("{}: material library {} not found (missing MTL file next to the OBJ)", path,
         listed.empty() ? std::string("(unnamed)") : listed);
  }
  if (warning.find("Degenerated face") != std::string::npos)
    fail("{}: malformed OBJ: a face has fewer than 3 vertices (truncated file?)", path);
  if (warning.find("invalid vertex index") != std::string::npos)
    fail("{}: malformed OBJ: a face references a vertex that does not exist (truncated file?)", path);
  if (!error.empty()) log::warn("{}: {}", path, error);

  for (size_t v : scan.nonfinite_vertices)
    if (3 * v + 2 < attrib.vertices.size()) attrib.vertices[3 * v] = std::numeric_limits<tinyobj::real_t>::quiet_NaN();
  const size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3, nt = attrib.texcoords.size() / 2;

  Scene scene;
  scene.name = path;
  const size_t n_mtl = options.use_mtl ? materials.size() : 0;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  for (size_t i = 0; i < n_mtl; ++i) scene.materials.push_back(mtl_to_material(materials[i], path, scene, dir));
  const auto default_id = static_cast<uint32_t>(scene.materials.size());
  bool used_default = false;

  // Shading normals if the file has any; corners without a valid vn index get a zero
  // ("unknown") normal, filled in smoothly later (world/world.h).
  const bool with_normals = options.keep_normals && nn > 0;
  // Texture coordinates if the file has any (corners without a vt index get (0, 0)), stored as
  // (u, 1 - v) (math/vec.h). A vertex is then a (v, vt, vn) triple, so UV seams stay seams.
  const bool with_uvs = options.keep_uvs && nt > 0;
  const bool split = with_normals || with_uvs;
  size_t corners = 0;
  for (const auto& s : shapes) {
    for (unsigned fv : s.mesh.num_face_vertices)
      if (fv != 3) fail("{}: malformed OBJ: face with {} vertices after triangulation in '{}'", path, fv, s.name);
    for (const auto& idx : s.mesh.indices) {
      ++corners;
      if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
        fail("{}: malformed OBJ: face in '{}' references vertex {} but the file has {} (truncated file?)", path, s.name,
             idx.vertex_index + 1, nv);
    }
  }
  if (corners == 0) fail("{}: OBJ has no faces (empty mesh)", path);

  TriangleMesh& mesh = scene.mesh;
  auto pos = [&](int i) {
    return Vec3{attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};
  };
  struct CornerKey {
    uint32_t v, n, t;
    bool operator==(const CornerKey&) const = default;
  };
  struct CornerHash {
    size_t operator()(const CornerKey& k) const {
      return size_t((uint64_t(k.v) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(k.n) * 0xC2B2AE3D27D4EB4Full) ^
                    (uint64_t(k.t) * 0x165667B19E3779F9ull));
    }
  };
  std::unordered_map<CornerKey, uint32_t, CornerHash> pair_to_vertex;
  if (!split) {
    mesh.positions.reserve(nv);
    for (size_t i = 0; i < nv; ++i) mesh.positions.push_back(pos(int(i)));
  }
  auto vertex_of = [&](const tinyobj::index_t& idx) -> uint32_t {
    if (!split) return uint32_t(idx.vertex_index);
    const bool has_n = with_normals && idx.normal_index >= 0 && size_t(idx.normal_index) < nn;
    const bool has_t = with_uvs && idx.texcoord_index >= 0 && size_t(idx.texcoord_index) < nt;
    const CornerKey key{uint32_t(idx.vertex_index), has_n ? uint32_t(idx.normal_index) : UINT32_MAX,
                        has_t ? uint32_t(idx.texcoord_index) : UINT32_MAX};
    auto [it, inserted] = pair_to_vertex.emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) {
      mesh.positions.push_back(pos(idx.vertex_index));
      const int n = idx.normal_index, t = idx.texcoord_index;
      if (with_normals)
        mesh.normals.push_back(has_n ? Vec3{attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2]}
                                     : Vec3{});
      if (with_uvs)
        mesh.uvs.push_back(has_t ? Vec2{float(attrib.texcoords[2 * t]), 1.0f - float(attrib.texcoords[2 * t + 1])}
                                 : Vec2{});
    }
    return it->second;
  };
  mesh.triangles.reserve(corners / 3);
  mesh.material_ids.reserve(corners / 3);
  for (const auto& s : shapes) {
    const auto& ix = s.mesh.indices;
    for (size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f) {
      mesh.triangles.push_back({vertex_of(ix[3 * f]), vertex_of(ix[3 * f + 1]), vertex_of(ix[3 * f + 2])});
      int mid = f < s.mesh.material_ids.size() ? s.mesh.material_ids[f] : -1;
      if (mid < 0 || size_t(mid) >= n_mtl) {
        mid = int(default_id);
        used_default = true;
      }
      mesh.material_ids.push_back(uint32_t(mid));
    }
  }
  if (used_default) scene.materials.push_back(default_material());
  if (warning.find("not found in .mtl") != std::string::npos)
    log::warn("{}: some usemtl names are not defined in the MTL; those faces use the default grey material", path);
  return scene;
}

}  // namespace metrolux
