#include "metrolux/scene/gltf_loader.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <tiny_gltf.h>

#include <cstring>
#include <set>

namespace metrolux {

Material gltf_pbr_to_phong(const std::string& name, Rgb base, float metallic, float roughness, Rgb emission) {
  Material m;
  m.name = name;
  metallic = std::clamp(metallic, 0.0f, 1.0f);
  roughness = std::clamp(roughness, 0.0f, 1.0f);
  for (int c = 0; c < 3; ++c) {
    float b = std::clamp(base[c], 0.0f, 1.0f);
    m.kd[c] = b * (1 - metallic);
    m.ks[c] = std::min(0.04f * (1 - metallic) + b * metallic, 1.0f - m.kd[c]);
  }
  double alpha = double(roughness) * roughness;
  double n = alpha > 0 ? 2.0 / (alpha * alpha) - 2.0 : 1e300;
  m.exponent = float(std::clamp(n, 1.0, 10000.0));
  m.Le = emission;
  return m;
}

namespace {

struct GltfContext {
  const std::string& path;
  const tinygltf::Model& model;
};

// Byte pointer and stride of element 0 of an accessor, checked against its buffer view/buffer.
struct AccessorView {
  const unsigned char* data = nullptr;
  size_t stride = 0, count = 0;
  int component_type = 0, components = 0;
};

AccessorView view_of(const GltfContext& g, int accessor_index, const char* what) {
  const auto& model = g.model;
  if (accessor_index < 0 || size_t(accessor_index) >= model.accessors.size())
    fail("{}: malformed glTF: {} accessor index {} out of range", g.path, what, accessor_index);
  const auto& acc = model.accessors[size_t(accessor_index)];
  if (acc.sparse.isSparse) fail("{}: sparse accessor {} ({}) is not supported", g.path, accessor_index, what);
  if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
    fail("{}: malformed glTF: accessor {} ({}) has no valid bufferView", g.path, accessor_index, what);
  const auto& bv = model.bufferViews[size_t(acc.bufferView)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
    fail("{}: malformed glTF: bufferView {} has no valid buffer", g.path, acc.bufferView);
  const auto& buf = model.buffers[size_t(bv.buffer)];
  AccessorView v;
  v.component_type = acc.componentType;
  v.components = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  int csize = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
  if (v.components <= 0 || csize <= 0) fail("{}: malformed glTF: accessor {} has an invalid type", g.path, accessor_index);
  int stride = acc.ByteStride(bv);
  if (stride <= 0) fail("{}: malformed glTF: accessor {} has an invalid byteStride", g.path, accessor_index);
  v.stride = size_t(stride);
  v.count = acc.count;
  size_t elem = size_t(v.components) * size_t(csize);
  size_t begin = bv.byteOffset + acc.byteOffset;
  size_t end = v.count == 0 ? begin : begin + v.stride * (v.count - 1) + elem;
  if (end > bv.byteOffset + bv.byteLength || end > buf.data.size())
    fail("{}: malformed glTF: accessor {} ({}) reads past the end of buffer {} ({} bytes; truncated .bin?)", g.path,
         accessor_index, what, bv.buffer, buf.data.size());
  v.data = buf.data.data() + begin;
  return v;
}

std::vector<Vec3> read_vec3(const GltfContext& g, int accessor_index, const char* what) {
  AccessorView v = view_of(g, accessor_index, what);
  if (v.components != 3 || v.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT)
    fail("{}: {} accessor {} is not a float VEC3 (unsupported)", g.path, what, accessor_index);
  std::vector<Vec3> out(v.count);
  for (size_t i = 0; i < v.count; ++i) std::memcpy(&out[i], v.data + i * v.stride, sizeof(float) * 3);
  return out;
}

std::vector<uint32_t> read_indices(const GltfContext& g, int accessor_index) {
  AccessorView v = view_of(g, accessor_index, "indices");
  if (v.components != 1) fail("{}: malformed glTF: index accessor {} is not SCALAR", g.path, accessor_index);
  std::vector<uint32_t> out(v.count);
  for (size_t i = 0; i < v.count; ++i) {
    const unsigned char* p = v.data + i * v.stride;
    switch (v.component_type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = *p; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); out[i] = s; break; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&out[i], p, 4); break;
      default: fail("{}: malformed glTF: index accessor {} has component type {}", g.path, accessor_index, v.component_type);
    }
  }
  return out;
}

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// Mean linear RGB of a decoded 8-bit image (sRGB-encoded, as glTF base colour textures are), or
// white if the image is not available.
Rgb mean_texel(const tinygltf::Image& img) {
  if (img.image.empty() || img.bits != 8 || img.component < 3 || img.width <= 0 || img.height <= 0) return Rgb(1.0f);
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(float(i) / 255.0f);
  Rgbd sum;
  size_t n = size_t(img.width) * size_t(img.height), comp = size_t(img.component);
  if (img.image.size() < n * comp) return Rgb(1.0f);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char* p = &img.image[i * comp];
    sum += Rgb{lut[p[0]], lut[p[1]], lut[p[2]]};
  }
  return sum.to_rgb(1.0 / double(n));
}

// The exact material (material/bsdf.h) of a glTF metallic-roughness material of base colour
// `base`: gltf_pbr with alpha = roughness^2, KHR_materials_ior's ior (1.5 if absent),
// KHR_materials_transmission's factor (thin-walled; its texture is ignored).
BsdfParams gltf_exact_bsdf(const tinygltf::Material& mat, Rgb base) {
  const auto& pbr = mat.pbrMetallicRoughness;
  BsdfParams p;
  p.type = BsdfType::gltf_pbr;
  p.albedo = Rgb{std::clamp(base.r, 0.0f, 1.0f), std::clamp(base.g, 0.0f, 1.0f), std::clamp(base.b, 0.0f, 1.0f)};
  p.metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
  const float roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
  p.alpha = roughness * roughness;
  auto number = [&](const char* ext, const char* key, double fallback) {
    auto it = mat.extensions.find(ext);
    if (it == mat.extensions.end() || !it->second.Has(key) || !it->second.Get(key).IsNumber()) return fallback;
    return it->second.Get(key).GetNumberAsDouble();
  };
  const double ior = number("KHR_materials_ior", "ior", 1.5);
  p.ior = ior > 1.0 && ior < 10.0 ? float(ior) : 1.5f;
  p.transmission = std::clamp(float(number("KHR_materials_transmission", "transmissionFactor", 0.0)), 0.0f, 1.0f);
  return p;
}

Material convert_material(const GltfContext& g, const tinygltf::Material& mat, size_t index) {
  const auto& pbr = mat.pbrMetallicRoughness;
  Rgb base{float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2])};
  int tex = pbr.baseColorTexture.index;
  if (tex >= 0 && size_t(tex) < g.model.textures.size()) {
    int src = g.model.textures[size_t(tex)].source;
    if (src >= 0 && size_t(src) < g.model.images.size()) base *= mean_texel(g.model.images[size_t(src)]);
  }
  Rgb emission{float(mat.emissiveFactor[0]), float(mat.emissiveFactor[1]), float(mat.emissiveFactor[2])};
  auto ext = mat.extensions.find("KHR_materials_emissive_strength");
  if (ext != mat.extensions.end() && ext->second.Has("emissiveStrength"))
    emission *= float(ext->second.Get("emissiveStrength").GetNumberAsDouble());
  std::string name = mat.name.empty() ? "material" + std::to_string(index) : mat.name;
  Material m = gltf_pbr_to_phong(name, base, float(pbr.metallicFactor), float(pbr.roughnessFactor), emission);
  m.bsdf = gltf_exact_bsdf(mat, base);
  if (mat.alphaMode == "BLEND")
    log::warn("{}: material '{}' is alpha blended; not supported, rendered opaque", g.path, name);
  return m;
}

Affine node_transform(const tinygltf::Node& node) {
  Affine a;
  if (node.matrix.size() == 16) {  // column-major
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a.m[r][c] = node.matrix[size_t(c * 4 + r)];
    return a;
  }
  if (node.translation.size() == 3)
    a = Affine::translate({float(node.translation[0]), float(node.translation[1]), float(node.translation[2])});
  if (node.rotation.size() == 4)
    a = a * Affine::quaternion(node.rotation[0], node.rotation[1], node.rotation[2], node.rotation[3]);
  if (node.scale.size() == 3) a = a * Affine::scale({float(node.scale[0]), float(node.scale[1]), float(node.scale[2])});
  return a;
}

struct Walker {
  const GltfContext& g;
  Scene& scene;
  uint32_t default_material_id;
  bool used_default = false;
  size_t skipped_primitives = 0;

  void primitive(const tinygltf::Primitive& prim, const Affine& world) {
    int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++skipped_primitives;
      return;
    }
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) fail("{}: malformed glTF: a primitive has no POSITION attribute", g.path);
    TriangleMesh part;
    part.positions = read_vec3(g, pos_it->second, "POSITION");
    auto n_it = prim.attributes.find("NORMAL");
    if (n_it != prim.attributes.end()) {
      part.normals = read_vec3(g, n_it->second, "NORMAL");
      if (part.normals.size() != part.positions.size()) part.normals.clear();
    }
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      idx = read_indices(g, prim.indices);
    } else {
      idx.resize(part.positions.size());
      for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
    }
    for (uint32_t i : idx)
      if (i >= part.positions.size())
        fail("{}: malformed glTF: index {} out of range ({} vertices)", g.path, i, part.positions.size());
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (size_t i = 0; i + 2 < idx.size(); i += 3) part.triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        part.triangles.push_back(i % 2 == 0 ? std::array{idx[i], idx[i + 1], idx[i + 2]}
                                            : std::array{idx[i + 1], idx[i], idx[i + 2]});
    } else {
      for (size_t i = 1; i + 1 < idx.size(); ++i) part.triangles.push_back({idx[0], idx[i], idx[i + 1]});
    }
    uint32_t mid;
    if (prim.material >= 0 && size_t(prim.material) < g.model.materials.size()) {
      mid = uint32_t(prim.material);
    } else {
      mid = default_material_id;
      used_default = true;
    }
    part.material_ids.assign(part.triangles.size(), mid);
    transform_mesh(part, world);
    scene.mesh.append(part, 0);
  }

  void node(int index, const Affine& parent, size_t depth) {
    const auto& nodes = g.model.nodes;
    if (index < 0 || size_t(index) >= nodes.size()) fail("{}: malformed glTF: node index {} out of range", g.path, index);
    if (depth > nodes.size()) fail("{}: malformed glTF: the node hierarchy has a cycle", g.path);
    const auto& n = nodes[size_t(index)];
    Affine world = parent * node_transform(n);
    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= g.model.meshes.size()) fail("{}: malformed glTF: mesh index {} out of range", g.path, n.mesh);
      for (const auto& prim : g.model.meshes[size_t(n.mesh)].primitives) primitive(prim, world);
    }
    if (n.camera >= 0 && size_t(n.camera) < g.model.cameras.size() && !scene.has_camera) {
      const auto& cam = g.model.cameras[size_t(n.camera)];
      if (cam.type == "perspective") {
        Camera c;
        c.eye = world.point({0, 0, 0});
        c.target = c.eye + normalize(world.vector({0, 0, -1}));
        c.up = normalize(world.vector({0, 1, 0}));
        c.fov_y_deg = float(cam.perspective.yfov * 180.0 / std::numbers::pi);
        c.height = 512;
        c.width = cam.perspective.aspectRatio > 0 ? int(std::lround(512 * cam.perspective.aspectRatio)) : 512;
        scene.camera = c;
        scene.has_camera = true;
      }
    }
    for (int child : n.children) node(child, world, depth + 1);
  }
};

}  // namespace

Scene load_gltf(const std::string& path) {
  require_readable_file(path, "glTF file");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  bool binary = lower_extension(path) == ".glb";
  bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                   : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok || !err.empty()) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    fail("{}: cannot load glTF (malformed file or missing buffer): {}", path, err.empty() ? "unknown error" : err);
  }
  if (!warn.empty()) log::warn("{}: {}", path, warn);

  GltfContext g{path, model};
  Scene scene;
  scene.name = path;
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(convert_material(g, model.materials[i], i));
  Walker walker{g, scene, uint32_t(scene.materials.size())};

  if (!model.scenes.empty()) {
    int s = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
    for (int n : model.scenes[size_t(s)].nodes) walker.node(n, Affine{}, 0);
  } else {
    std::set<int> children;
    for (const auto& n : model.nodes) children.insert(n.children.begin(), n.children.end());
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!children.count(int(i))) walker.node(int(i), Affine{}, 0);
  }
  if (walker.skipped_primitives > 0)
    log::warn("{}: ignored {} point/line primitives (only triangles are rendered)", path, walker.skipped_primitives);
  if (walker.used_default) scene.materials.push_back(default_material());
  if (scene.mesh.triangles.empty()) fail("{}: glTF default scene has no triangles (empty mesh)", path);
  return scene;
}

}  // namespace metrolux
