#include "metrolux/scene/obj_loader.h"

#include "metrolux/scene/loader_util.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <tiny_obj_loader.h>

#include <cctype>
#include <filesystem>
#include <limits>
#include <fstream>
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

Material mtl_to_material(const tinyobj::material_t& mtl, const std::string& where) {
  Material m;
  m.name = mtl.name;
  m.kd = rgb(mtl.diffuse);
  m.ks = rgb(mtl.specular);
  m.exponent = std::clamp(float(mtl.shininess), 0.0f, 10000.0f);
  m.Le = rgb(mtl.emission);
  Rgb ka = rgb(mtl.ambient);
  if (!m.is_emissive() && max_component(ka) > 1.0f) {
    m.Le = ka;
    log::info("{}: material '{}' has Ka {} {} {} > 1 and no Ke; treating Ka as emission Le (embree convention)",
              where, m.name, ka.r, ka.g, ka.b);
  }
  if (mtl.illum == 0 || mtl.illum == 1) m.ks = Rgb(0.0f);
  if (obj_exact_bsdf(mtl, where, m.bsdf)) {
    log::info("{}: material '{}' (illum {}) is glass: a smooth dielectric of index {}, transmission {} {} {}", where,
              m.name, mtl.illum, m.bsdf.ior, m.bsdf.transmittance.r, m.bsdf.transmittance.g, m.bsdf.transmittance.b);
  } else if (mtl.dissolve < 1.0f) {
    log::warn("{}: material '{}' is partly transparent (d {}); not supported, rendered opaque with kd={} {} {}, "
              "ks={} {} {}",
              where, m.name, mtl.dissolve, m.kd.r, m.kd.g, m.kd.b, m.ks.r, m.ks.g, m.ks.b);
  }
  return m;
}

// Names listed on `mtllib` lines of the OBJ (read only when tinyobjloader reports that a material
// file could not be loaded, to name it in the error).
std::vector<std::string> mtllib_names(const std::string& path) {
  std::vector<std::string> names;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    if (ls >> key && key == "mtllib")
      for (std::string name; ls >> name;) names.push_back(name);
  }
  return names;
}

// tinyobjloader reads a non-numeric coordinate such as "nan" or "inf" as 0, which would turn a
// broken vertex into a plausible one. Returns the 0-based indices of `v` lines holding such a
// token so that the loader can mark them non-finite (clean_mesh then drops their triangles).
std::vector<size_t> nonfinite_vertex_lines(const std::string& path) {
  std::vector<size_t> out;
  std::string bytes = read_file_bytes(path);
  auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  bool suspicious = false;
  for (size_t i = 0; i + 2 < bytes.size() && !suspicious; ++i) {
    char a = lower(bytes[i]), b = lower(bytes[i + 1]), c = lower(bytes[i + 2]);
    suspicious = (a == 'n' && b == 'a' && c == 'n') || (a == 'i' && b == 'n' && c == 'f');
  }
  if (!suspicious) return out;
  std::istringstream in(bytes);
  std::string line;
  size_t vertex = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key != "v") continue;
    bool bad = false;
    for (std::string tok; ls >> tok;) {
      for (auto& ch : tok) ch = lower(ch);
      bad = bad || tok.find("nan") != std::string::npos || tok.find("inf") != std::string::npos;
    }
    if (bad) out.push_back(vertex);
    ++vertex;
  }
  return out;
}

}  // namespace

Scene load_obj(const std::string& path, const ObjLoadOptions& options) {
  require_readable_file(path, "OBJ file");
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = std::filesystem::path(path).parent_path().string();
  if (!config.mtl_search_path.empty()) config.mtl_search_path += "/";
  tinyobj::ObjReader reader;
  bool ok = reader.ParseFromFile(path, config);
  const std::string& warning = reader.Warning();
  if (!ok) fail("{}: cannot parse OBJ (malformed): {}", path, reader.Error());
  if (options.use_mtl && warning.find("Failed to load material file") != std::string::npos) {
    std::string listed;
    for (const auto& n : mtllib_names(path)) listed += (listed.empty() ? "" : ", ") + n;
    fail("{}: material library {} not found (missing MTL file next to the OBJ)", path,
         listed.empty() ? std::string("(unnamed)") : listed);
  }
  if (warning.find("Degenerated face") != std::string::npos)
    fail("{}: malformed OBJ: a face has fewer than 3 vertices (truncated file?)", path);
  if (warning.find("invalid vertex index") != std::string::npos)
    fail("{}: malformed OBJ: a face references a vertex that does not exist (truncated file?)", path);
  if (!reader.Error().empty()) log::warn("{}: {}", path, reader.Error());

  tinyobj::attrib_t attrib = reader.GetAttrib();
  for (size_t v : nonfinite_vertex_lines(path))
    if (3 * v + 2 < attrib.vertices.size()) attrib.vertices[3 * v] = std::numeric_limits<tinyobj::real_t>::quiet_NaN();
  const auto& shapes = reader.GetShapes();
  const size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3;

  Scene scene;
  scene.name = path;
  const size_t n_mtl = options.use_mtl ? reader.GetMaterials().size() : 0;
  for (size_t i = 0; i < n_mtl; ++i) scene.materials.push_back(mtl_to_material(reader.GetMaterials()[i], path));
  const auto default_id = static_cast<uint32_t>(scene.materials.size());
  bool used_default = false;

  // Shading normals if the file has any; corners without a valid vn index get a zero
  // ("unknown") normal, filled in smoothly later (world/world.h).
  const bool with_normals = options.keep_normals && nn > 0;
  size_t corners = 0;
  for (const auto& s : shapes) {
    for (unsigned fv : s.mesh.num_face_vertices)
      if (fv != 3) fail("{}: malformed OBJ: face with {} vertices after triangulation in '{}'", path, fv, s.name);
    for (const auto& idx : s.mesh.indices) {
      ++corners;
      if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
        fail("{}: malformed OBJ: face in '{}' references vertex {} but the file has {} (truncated file?)", path,
             s.name, idx.vertex_index + 1, nv);
    }
  }
  if (corners == 0) fail("{}: OBJ has no faces (empty mesh)", path);

  TriangleMesh& mesh = scene.mesh;
  auto pos = [&](int i) {
    return Vec3{attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};
  };
  std::unordered_map<uint64_t, uint32_t> pair_to_vertex;
  if (!with_normals) {
    mesh.positions.reserve(nv);
    for (size_t i = 0; i < nv; ++i) mesh.positions.push_back(pos(int(i)));
  }
  auto vertex_of = [&](const tinyobj::index_t& idx) -> uint32_t {
    if (!with_normals) return uint32_t(idx.vertex_index);
    const bool has_n = idx.normal_index >= 0 && size_t(idx.normal_index) < nn;
    const uint32_t n_key = has_n ? uint32_t(idx.normal_index) : UINT32_MAX;
    uint64_t key = (uint64_t(uint32_t(idx.vertex_index)) << 32) | n_key;
    auto [it, inserted] = pair_to_vertex.emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) {
      mesh.positions.push_back(pos(idx.vertex_index));
      const int n = idx.normal_index;
      mesh.normals.push_back(has_n ? Vec3{attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2]}
                                   : Vec3{});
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
