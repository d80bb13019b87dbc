#include "metrolux/scene/gltf_loader.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/texture/texture_file.h"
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

std::vector<Vec2> read_vec2(const GltfContext& g, int accessor_index, const char* what) {
  AccessorView v = view_of(g, accessor_index, what);
  if (v.components != 2) fail("{}: {} accessor {} is not a VEC2", g.path, what, accessor_index);
  std::vector<Vec2> out(v.count);
  for (size_t i = 0; i < v.count; ++i) {
    const unsigned char* p = v.data + i * v.stride;
    float f[2] = {0, 0};
    for (int c = 0; c < 2; ++c) {
      switch (v.component_type) {  // glTF 2.0: float, or normalised unsigned byte / short
        case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&f[c], p + 4 * c, 4); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: f[c] = float(p[c]) / 255.0f; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t u; std::memcpy(&u, p + 2 * c, 2); f[c] = float(u) / 65535.0f; break; }
        default: fail("{}: {} accessor {} has component type {} (float, ubyte or ushort expected)", g.path, what,
                      accessor_index, v.component_type);
      }
    }
    out[i] = {f[0], f[1]};
  }
  return out;
}

Wrap wrap_of(int gl_wrap) {
  switch (gl_wrap) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::mirror;
    default: return Wrap::repeat;
  }
}

// The texture of a textureInfo (its image decoded once into scene.textures, its sampler's wrap
// modes, its KHR_texture_transform); invalid if there is none. Only TEXCOORD_0 is read: another
// set is a warning and the texture uses TEXCOORD_0.
TextureRef gltf_texture(const GltfContext& g, Scene& scene, int index, int texcoord, const tinygltf::ExtensionMap& ext,
                        TexelEncoding encoding, const std::string& material) {
  TextureRef ref;
  if (index < 0 || size_t(index) >= g.model.textures.size()) return ref;
  const tinygltf::Texture& tex = g.model.textures[size_t(index)];
  if (tex.source < 0 || size_t(tex.source) >= g.model.images.size()) return ref;
  const tinygltf::Image& img = g.model.images[size_t(tex.source)];
  if (img.image.empty() || img.width <= 0 || img.height <= 0) {
    log::warn("{}: material '{}': image {} could not be decoded; the material uses its constant colour", g.path, material,
              tex.source);
    return ref;
  }
  if (texcoord != 0)
    log::warn("{}: material '{}': texture uses TEXCOORD_{}; only TEXCOORD_0 is read", g.path, material, texcoord);
  const std::string name = g.path + ": image " + std::to_string(tex.source) + (img.uri.empty() ? "" : " (" + img.uri + ")");
  try {
    ref.id = scene.textures.get_or_add(name + (encoding == TexelEncoding::srgb ? "#srgb" : "#linear"), [&] {
      return texture_from_pixels(name, img.width, img.height, img.component, img.bits, img.image.data(),
                                 img.image.size(), encoding);
    });
  } catch (const Error& e) {
    log::warn("{}: material '{}': {}; the material uses its constant colour", g.path, material, e.what());
    return TextureRef{};
  }
  if (tex.sampler >= 0 && size_t(tex.sampler) < g.model.samplers.size()) {
    ref.wrap_u = wrap_of(g.model.samplers[size_t(tex.sampler)].wrapS);
    ref.wrap_v = wrap_of(g.model.samplers[size_t(tex.sampler)].wrapT);
  }
  auto it = ext.find("KHR_texture_transform");
  if (it != ext.end() && it->second.IsObject()) {
    const tinygltf::Value& t = it->second;
    auto vec2 = [&](const char* key, Vec2 fallback) {
      if (!t.Has(key) || !t.Get(key).IsArray() || t.Get(key).ArrayLen() != 2) return fallback;
      return Vec2{float(t.Get(key).Get(0).GetNumberAsDouble()), float(t.Get(key).Get(1).GetNumberAsDouble())};
    };
    const float rotation = t.Has("rotation") ? float(t.Get("rotation").GetNumberAsDouble()) : 0.0f;
    ref.transform = UvTransform::khr(vec2("offset", {0, 0}), rotation, vec2("scale", {1, 1}));
    if (t.Has("texCoord") && t.Get("texCoord").GetNumberAsInt() != 0)
      log::warn("{}: material '{}': KHR_texture_transform texCoord {} ignored (TEXCOORD_0 is used)", g.path, material,
                t.Get("texCoord").GetNumberAsInt());
  }
  return ref;
}

Material convert_material(const GltfContext& g, Scene& scene, const tinygltf::Material& mat, size_t index) {
  const auto& pbr = mat.pbrMetallicRoughness;
  Rgb base{float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2])};
  Rgb emission{float(mat.emissiveFactor[0]), float(mat.emissiveFactor[1]), float(mat.emissiveFactor[2])};
  auto ext = mat.extensions.find("KHR_materials_emissive_strength");
  if (ext != mat.extensions.end() && ext->second.Has("emissiveStrength"))
    emission *= float(ext->second.Get("emissiveStrength").GetNumberAsDouble());
  std::string name = mat.name.empty() ? "material" + std::to_string(index) : mat.name;
  // The base colour texture scales kd (and ks where the material is mostly metal: ks is then the
  // base colour); the emissive texture scales Le. The constants are made with the textures' means
  // (texture/texture.h: the parameter at a point is the constant times texel / mean).
  const TextureRef base_map = gltf_texture(g, scene, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                           pbr.baseColorTexture.extensions, TexelEncoding::srgb, name);
  if (base_map.valid()) base *= scene.textures[base_map.id].mean().rgb;
  const TextureRef emission_map = gltf_texture(g, scene, mat.emissiveTexture.index, mat.emissiveTexture.texCoord,
                                               mat.emissiveTexture.extensions, TexelEncoding::srgb, name);
  if (emission_map.valid()) emission *= scene.textures[emission_map.id].mean().rgb;
  Material m = gltf_pbr_to_phong(name, base, float(pbr.metallicFactor), float(pbr.roughnessFactor), emission);
  if (base_map.valid()) {
    m.kd_map = base_map;
    if (pbr.metallicFactor >= 0.5) m.ks_map = base_map;
  }
  m.Le_map = emission_map;
  // Alpha (docs/DESIGN.md §2.5): MASK cuts at alphaCutoff, BLEND is a stochastic cutoff.
  if (mat.alphaMode == "MASK" || mat.alphaMode == "BLEND") {
    m.alpha = float(std::clamp(pbr.baseColorFactor[3], 0.0, 1.0));
    m.alpha_map = base_map;
    m.alpha_mode = mat.alphaMode == "MASK" ? AlphaMode::mask : AlphaMode::blend;
    m.alpha_cutoff = float(mat.alphaCutoff);
  }
  if (mat.extensions.count("KHR_materials_transmission"))
    log::warn("{}: material '{}' is transmissive; not supported, rendered opaque", g.path, name);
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
    auto t_it = prim.attributes.find("TEXCOORD_0");
    if (t_it != prim.attributes.end()) {
      part.uvs = read_vec2(g, t_it->second, "TEXCOORD_0");
      if (part.uvs.size() != part.positions.size()) part.uvs.clear();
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
  for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(convert_material(g, scene, model.materials[i], i));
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
