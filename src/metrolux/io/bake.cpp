#include "metrolux/io/bake.h"

#include "metrolux/util/error.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <unordered_map>

namespace metrolux {

namespace {
std::string lower_extension(const std::string& path) {
  auto slash = path.find_last_of('/');
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

BakeFormat bake_format_of(const std::string& path) {
  std::string ext = lower_extension(path);
  if (ext == ".ply") return BakeFormat::ply;
  if (ext == ".gltf") return BakeFormat::gltf;
  if (ext == ".glb") return BakeFormat::glb;
  fail("{}: unknown bake format '{}' (supported: .ply, .gltf, .glb)", path, ext);
}

BakeMesh make_bake_mesh(const TriangleMesh& mesh, const std::vector<Rgb>& front_radiance,
                        const std::vector<Rgb>& back_radiance, const BakeOptions& options,
                        const std::vector<float>& front_weights, const std::vector<float>& back_weights) {
  if (front_radiance.size() != mesh.triangle_count() || back_radiance.size() != mesh.triangle_count())
    fail("bake: {} / {} side values for {} triangles", front_radiance.size(), back_radiance.size(),
         mesh.triangle_count());
  const VertexRadiance radiance =
      make_vertex_radiance(mesh, front_radiance, back_radiance, options.crease_angle_deg, front_weights, back_weights);
  BakeMesh out;
  out.radiance_scale = std::exp2(options.exposure_stops);
  // Output vertex of (smooth vertex, side), made on first use.
  std::vector<uint32_t> id_of(2 * radiance.smooth.vertex_count(), UINT32_MAX);
  auto vertex = [&](uint32_t smooth_vertex, bool front) {
    uint32_t& id = id_of[2 * smooth_vertex + (front ? 0 : 1)];
    if (id == UINT32_MAX) {
      id = static_cast<uint32_t>(out.positions.size());
      out.positions.push_back(mesh.positions[radiance.smooth.position_index[smooth_vertex]]);
      Rgb c = (front ? radiance.front : radiance.back)[smooth_vertex] * out.radiance_scale;
      out.colors.push_back({std::max(c.r, 0.0f), std::max(c.g, 0.0f), std::max(c.b, 0.0f)});
    }
    return id;
  };
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const auto& c = radiance.smooth.corners[t];
    const bool front_lit = luminance(front_radiance[t]) > 0;
    const bool back_lit = luminance(back_radiance[t]) > 0;
    if (front_lit || !back_lit) {
      out.triangles.push_back({vertex(c[0], true), vertex(c[1], true), vertex(c[2], true)});
      ++(front_lit ? out.front_faces : out.dark_faces);
    }
    if (back_lit) {
      out.triangles.push_back({vertex(c[0], false), vertex(c[2], false), vertex(c[1], false)});
      ++out.back_faces;
    }
  }
  return out;
}

namespace {

void write_ply(const BakeMesh& bake, const std::string& path) {
  std::ofstream file(path, std::ios::binary);
  if (!file) fail("{}: cannot open for writing", path);
  file << "ply\nformat binary_little_endian 1.0\n"
       << "comment metrolux bake: linear outgoing radiance Le + Ld per vertex\n"
       << "comment metrolux radiance_scale " << bake.radiance_scale << "\n"
       << "element vertex " << bake.positions.size() << "\n"
       << "property float x\nproperty float y\nproperty float z\n"
       << "property float red\nproperty float green\nproperty float blue\n"
       << "element face " << bake.triangles.size() << "\n"
       << "property list uchar uint vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
  std::vector<char> buffer;
  buffer.reserve(bake.positions.size() * 24 + bake.triangles.size() * 13);
  auto put = [&](const void* data, size_t bytes) {
    const char* p = static_cast<const char*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
  };
  for (size_t i = 0; i < bake.positions.size(); ++i) {
    float v[6] = {bake.positions[i].x, bake.positions[i].y, bake.positions[i].z,
                  bake.colors[i].r,    bake.colors[i].g,    bake.colors[i].b};
    put(v, sizeof v);
  }
  for (const auto& t : bake.triangles) {
    unsigned char n = 3;
    put(&n, 1);
    put(t.data(), 3 * sizeof(uint32_t));
  }
  file.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  file.close();
  if (!file) fail("{}: write failed", path);
}

void write_gltf(const BakeMesh& bake, const std::string& path, bool binary) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "metrolux";
  tinygltf::Value::Object extras;
  extras["metrolux_radiance_scale"] = tinygltf::Value(static_cast<double>(bake.radiance_scale));
  extras["metrolux_content"] = tinygltf::Value(std::string("COLOR_0 = linear outgoing radiance Le + Ld"));
  model.asset.extras = tinygltf::Value(extras);

  // One buffer: positions, colours, indices.
  const size_t nv = bake.positions.size(), nt = bake.triangles.size();
  const size_t pos_bytes = nv * 12, col_bytes = nv * 12, idx_bytes = nt * 12;
  tinygltf::Buffer buffer;
  buffer.data.resize(pos_bytes + col_bytes + idx_bytes);
  unsigned char* dst = buffer.data.data();
  for (size_t i = 0; i < nv; ++i) {
    float p[3] = {bake.positions[i].x, bake.positions[i].y, bake.positions[i].z};
    float c[3] = {bake.colors[i].r, bake.colors[i].g, bake.colors[i].b};
    std::memcpy(dst + 12 * i, p, 12);
    std::memcpy(dst + pos_bytes + 12 * i, c, 12);
  }
  if (nt > 0) std::memcpy(dst + pos_bytes + col_bytes, bake.triangles.data(), idx_bytes);
  model.buffers.push_back(std::move(buffer));

  auto add_view = [&](size_t offset, size_t length, int target) {
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = length;
    view.target = target;
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size() - 1);
  };
  const int pos_view = add_view(0, pos_bytes, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int col_view = add_view(pos_bytes, col_bytes, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int idx_view = add_view(pos_bytes + col_bytes, idx_bytes, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (Vec3 p : bake.positions) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  tinygltf::Accessor positions;
  positions.bufferView = pos_view;
  positions.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  positions.count = nv;
  positions.type = TINYGLTF_TYPE_VEC3;
  positions.minValues = {lo.x, lo.y, lo.z};
  positions.maxValues = {hi.x, hi.y, hi.z};
  model.accessors.push_back(positions);
  tinygltf::Accessor colors;
  colors.bufferView = col_view;
  colors.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  colors.count = nv;
  colors.type = TINYGLTF_TYPE_VEC3;
  model.accessors.push_back(colors);
  tinygltf::Accessor indices;
  indices.bufferView = idx_view;
  indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  indices.count = 3 * nt;
  indices.type = TINYGLTF_TYPE_SCALAR;
  model.accessors.push_back(indices);

  tinygltf::Material material;
  material.name = "metrolux_baked_radiance";
  material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
  material.pbrMetallicRoughness.metallicFactor = 0;
  material.pbrMetallicRoughness.roughnessFactor = 1;
  material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  model.materials.push_back(material);
  model.extensionsUsed.push_back("KHR_materials_unlit");

  tinygltf::Primitive primitive;
  primitive.attributes["POSITION"] = 0;
  primitive.attributes["COLOR_0"] = 1;
  primitive.indices = 2;
  primitive.material = 0;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.name = "metrolux_bake";
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "metrolux_bake";
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/true,
                                   /*prettyPrint=*/!binary, /*writeBinary=*/binary))
    fail("{}: cannot write glTF (tinygltf failed to write the file)", path);
}

}  // namespace

void write_bake(const BakeMesh& bake, const std::string& path) {
  switch (bake_format_of(path)) {
    case BakeFormat::ply: write_ply(bake, path); return;
    case BakeFormat::gltf: write_gltf(bake, path, false); return;
    case BakeFormat::glb: write_gltf(bake, path, true); return;
  }
}

}  // namespace metrolux
