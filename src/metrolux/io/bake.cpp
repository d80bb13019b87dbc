#include "metrolux/io/bake.h"

#include "metrolux/util/atomic_file.h"
#include "metrolux/image/formats.h"  // encode_srgb8
#include "metrolux/util/error.h"
#include "metrolux/util/path.h"
#include "metrolux/util/version.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>
#include <unordered_map>

namespace metrolux {

namespace {
Rgb non_negative(Rgb c) { return {std::max(c.r, 0.0f), std::max(c.g, 0.0f), std::max(c.b, 0.0f)}; }
Rgb clamp01(Rgb c) { return {std::min(c.r, 1.0f), std::min(c.g, 1.0f), std::min(c.b, 1.0f)}; }

// Unit vector of a double sum; the z axis if it has no usable length.
Vec3 unit_or_z(double x, double y, double z) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0) || !std::isfinite(len)) return {0, 0, 1};
  return {static_cast<float>(x / len), static_cast<float>(y / len), static_cast<float>(z / len)};
}
}  // namespace

BakeFormat bake_format_of(const std::string& path) {
  std::string ext = lower_extension(path);
  if (ext == ".ply") return BakeFormat::ply;
  if (ext == ".gltf") return BakeFormat::gltf;
  if (ext == ".glb") return BakeFormat::glb;
  fail("{}: unknown bake format '{}' (supported: .ply, .gltf, .glb)", path, ext);
}

size_t BakeMesh::vertex_count() const {
  size_t n = 0;
  for (const auto& g : groups) n += g.positions.size();
  return n;
}

size_t BakeMesh::triangle_count() const {
  size_t n = 0;
  for (const auto& g : groups) n += g.triangles.size();
  return n;
}

BakeMesh make_bake_mesh(const TriangleMesh& mesh, const std::vector<Material>& materials,
                        const std::vector<Rgb>& front_radiance, const std::vector<Rgb>& back_radiance,
                        const BakeOptions& options, const std::vector<float>& front_weights,
                        const std::vector<float>& back_weights) {
  const size_t nt = mesh.triangle_count();
  if (front_radiance.size() != nt || back_radiance.size() != nt)
    fail("bake: {} / {} side values for {} triangles", front_radiance.size(), back_radiance.size(), nt);
  if (!(options.metres_per_unit > 0) || !std::isfinite(options.metres_per_unit))
    fail("bake: the scale must be a positive number of metres per scene unit (got {})", options.metres_per_unit);
  if (!std::isfinite(options.exposure_stops)) fail("bake: the exposure must be finite");
  for (uint32_t id : mesh.material_ids)
    if (id >= materials.size()) fail("bake: material id {} out of range ({} materials)", id, materials.size());
  const VertexRadiance radiance =
      make_vertex_radiance(mesh, front_radiance, back_radiance, options.crease_angle_deg, front_weights, back_weights);
  const SmoothVertices& smooth = radiance.smooth;

  // Normal of each smooth vertex: area-weighted sum of its triangles' geometric normals
  // (cross_normal has length 2A), accumulated in double.
  std::vector<std::array<double, 3>> normal_sum(smooth.vertex_count(), {0, 0, 0});
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 n = mesh.cross_normal(t);
    for (uint32_t v : smooth.corners[t])
      for (int k = 0; k < 3; ++k) normal_sum[v][k] += n[k];
  }

  BakeMesh out;
  out.exposure_stops = options.exposure_stops;
  out.radiance_scale = std::exp2(options.exposure_stops);
  out.metres_per_unit = options.metres_per_unit;
  auto material_of = [&](size_t t) { return mesh.material_ids.empty() ? 0u : mesh.material_ids[t]; };
  std::vector<int> group_of_material(std::max<size_t>(materials.size(), 1), -1);
  for (size_t t = 0; t < nt; ++t) group_of_material[material_of(t)] = 0;
  for (uint32_t m : options.exclude_materials)
    if (m < group_of_material.size()) group_of_material[m] = -1;
  for (uint32_t m = 0; m < group_of_material.size(); ++m) {
    if (group_of_material[m] < 0) continue;
    group_of_material[m] = static_cast<int>(out.groups.size());
    BakeGroup g;
    g.material_id = m;
    g.name = m < materials.size() && !materials[m].name.empty() ? materials[m].name : fmt::format("material_{}", m);
    out.groups.push_back(std::move(g));
  }

  // Output vertex of (smooth vertex, side) within its group, made on first use.
  std::vector<uint32_t> id_of(2 * smooth.vertex_count(), UINT32_MAX);
  auto vertex = [&](BakeGroup& g, uint32_t sv, bool front) {
    uint32_t& id = id_of[2 * sv + (front ? 0 : 1)];
    if (id == UINT32_MAX) {
      id = static_cast<uint32_t>(g.positions.size());
      g.positions.push_back(mesh.positions[smooth.position_index[sv]] * options.metres_per_unit);
      const Vec3 n = unit_or_z(normal_sum[sv][0], normal_sum[sv][1], normal_sum[sv][2]);
      g.normals.push_back(front ? n : -n);
      const Rgb L = non_negative((front ? radiance.front : radiance.back)[sv]);
      g.radiance.push_back(L);
      const Rgb scaled = L * out.radiance_scale;
      out.clipped_vertices += max_component(scaled) > 1.0f;
      g.colors.push_back(clamp01(scaled));
    }
    return id;
  };
  for (size_t t = 0; t < nt; ++t) {
    if (group_of_material[material_of(t)] < 0) continue;
    BakeGroup& g = out.groups[group_of_material[material_of(t)]];
    const auto& c = smooth.corners[t];
    g.triangles.push_back({vertex(g, c[0], true), vertex(g, c[1], true), vertex(g, c[2], true)});
    g.triangles.push_back({vertex(g, c[0], false), vertex(g, c[2], false), vertex(g, c[1], false)});
  }
  return out;
}

namespace {


std::string ply_bytes(const BakeMesh& bake) {
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n"
         << "comment metrolux " << kVersion << " bake: outgoing radiance Le + Ld per vertex, both sides of every patch\n"
         << "comment red green blue: sRGB-encoded min(1, radiance * radiance_scale)\n"
         << "comment radiance_r radiance_g radiance_b: linear HDR radiance, unscaled\n"
         << "comment exposure_stops " << bake.exposure_stops << "\n"
         << "comment radiance_scale " << bake.radiance_scale << "\n"
         << "comment metres_per_scene_unit " << bake.metres_per_unit << "\n";
  for (const auto& g : bake.groups) header << "comment material " << g.material_id << " " << g.name << "\n";
  header << "element vertex " << bake.vertex_count() << "\n"
         << "property float x\nproperty float y\nproperty float z\n"
         << "property float nx\nproperty float ny\nproperty float nz\n"
         << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         << "property float radiance_r\nproperty float radiance_g\nproperty float radiance_b\n"
         << "element face " << bake.triangle_count() << "\n"
         << "property list uchar uint vertex_indices\nproperty uint material_index\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
  std::string bytes = header.str();
  bytes.reserve(bytes.size() + bake.vertex_count() * 39 + bake.triangle_count() * 17);
  auto put = [&](const void* data, size_t n) { bytes.append(static_cast<const char*>(data), n); };
  for (const auto& g : bake.groups) {
    for (size_t i = 0; i < g.positions.size(); ++i) {
      const float pn[6] = {g.positions[i].x, g.positions[i].y, g.positions[i].z,
                           g.normals[i].x,   g.normals[i].y,   g.normals[i].z};
      put(pn, sizeof pn);
      const uint8_t rgb[3] = {encode_srgb8(g.colors[i].r), encode_srgb8(g.colors[i].g), encode_srgb8(g.colors[i].b)};
      put(rgb, sizeof rgb);
      const float L[3] = {g.radiance[i].r, g.radiance[i].g, g.radiance[i].b};
      put(L, sizeof L);
    }
  }
  uint32_t base = 0;
  for (const auto& g : bake.groups) {
    for (const auto& t : g.triangles) {
      const unsigned char n = 3;
      put(&n, 1);
      const uint32_t idx[4] = {base + t[0], base + t[1], base + t[2], g.material_id};
      put(idx, sizeof idx);
    }
    base += static_cast<uint32_t>(g.positions.size());
  }
  return bytes;
}

// Appends float VEC3 data to the buffer and returns the accessor index (min/max if asked).
int add_vec3_accessor(tinygltf::Model& model, const std::vector<Vec3>& data, bool with_bounds) {
  auto& buffer = model.buffers[0].data;
  const size_t offset = buffer.size();
  buffer.resize(offset + 12 * data.size());
  if (!data.empty()) std::memcpy(buffer.data() + offset, data.data(), 12 * data.size());
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = 12 * data.size();
  view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  model.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(model.bufferViews.size() - 1);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = data.size();
  a.type = TINYGLTF_TYPE_VEC3;
  if (with_bounds) {
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (Vec3 p : data) {
      lo = min(lo, p);
      hi = max(hi, p);
    }
    a.minValues = {lo.x, lo.y, lo.z};
    a.maxValues = {hi.x, hi.y, hi.z};
  }
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

std::vector<Vec3> as_vec3(const std::vector<Rgb>& c) {
  std::vector<Vec3> v(c.size());
  for (size_t i = 0; i < c.size(); ++i) v[i] = {c[i].r, c[i].g, c[i].b};
  return v;
}

std::string gltf_bytes(const BakeMesh& bake, bool binary) {
  static_assert(sizeof(Vec3) == 12 && sizeof(Rgb) == 12, "tightly packed float triples");
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("metrolux ") + kVersion;
  tinygltf::Value::Object info;
  info["exposure_stops"] = tinygltf::Value(static_cast<double>(bake.exposure_stops));
  info["radiance_scale"] = tinygltf::Value(static_cast<double>(bake.radiance_scale));
  info["metres_per_scene_unit"] = tinygltf::Value(static_cast<double>(bake.metres_per_unit));
  info["COLOR_0"] = tinygltf::Value(std::string("linear min(1, radiance * radiance_scale)"));
  info["_RADIANCE"] = tinygltf::Value(std::string("linear HDR outgoing radiance Le + Ld, scene radiance units, unscaled"));
  info["sides"] = tinygltf::Value(std::string("both sides of every patch; single-sided material, cull back faces"));
  tinygltf::Value::Object extras;
  extras["metrolux"] = tinygltf::Value(info);
  model.asset.extras = tinygltf::Value(extras);
  model.buffers.emplace_back();
  model.extensionsUsed.push_back("KHR_materials_unlit");

  tinygltf::Scene scene;
  for (const auto& g : bake.groups) {
    if (g.triangles.empty()) continue;
    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = add_vec3_accessor(model, g.positions, true);
    primitive.attributes["NORMAL"] = add_vec3_accessor(model, g.normals, false);
    primitive.attributes["COLOR_0"] = add_vec3_accessor(model, as_vec3(g.colors), false);
    primitive.attributes["_RADIANCE"] = add_vec3_accessor(model, as_vec3(g.radiance), false);
    {
      auto& buffer = model.buffers[0].data;
      const size_t offset = buffer.size(), bytes = 12 * g.triangles.size();
      buffer.resize(offset + bytes);
      std::memcpy(buffer.data() + offset, g.triangles.data(), bytes);
      tinygltf::BufferView view;
      view.buffer = 0;
      view.byteOffset = offset;
      view.byteLength = bytes;
      view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
      model.bufferViews.push_back(view);
      tinygltf::Accessor a;
      a.bufferView = static_cast<int>(model.bufferViews.size() - 1);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      a.count = 3 * g.triangles.size();
      a.type = TINYGLTF_TYPE_SCALAR;
      model.accessors.push_back(a);
      primitive.indices = static_cast<int>(model.accessors.size() - 1);
    }
    tinygltf::Material material;
    material.name = g.name;
    material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
    material.pbrMetallicRoughness.metallicFactor = 0;
    material.pbrMetallicRoughness.roughnessFactor = 1;
    material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
    model.materials.push_back(material);
    primitive.material = static_cast<int>(model.materials.size() - 1);
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = g.name;
    mesh.primitives.push_back(primitive);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = static_cast<int>(model.meshes.size() - 1);
    node.name = g.name;
    tinygltf::Value::Object node_extras;
    node_extras["metrolux_material_id"] = tinygltf::Value(static_cast<int>(g.material_id));
    node.extras = tinygltf::Value(node_extras);
    model.nodes.push_back(node);
    scene.nodes.push_back(static_cast<int>(model.nodes.size() - 1));
  }
  if (model.buffers[0].data.empty()) model.buffers.clear();  // glTF forbids an empty buffer
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream stream(std::ios::binary);
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/!binary, /*writeBinary=*/binary))
    fail("cannot serialise the glTF bake (tinygltf failed)");
  return std::move(stream).str();
}

}  // namespace

void write_bake(const BakeMesh& bake, const std::string& path) {
  std::string bytes;
  switch (bake_format_of(path)) {
    case BakeFormat::ply: bytes = ply_bytes(bake); break;
    case BakeFormat::gltf: bytes = gltf_bytes(bake, false); break;
    case BakeFormat::glb: bytes = gltf_bytes(bake, true); break;
  }
  write_file_atomically(path, bytes);  // temp file, checked, renamed (util/atomic_file.h)
}

}  // namespace metrolux
