#include "metrolux/scene/gltf_loader.h"

#include "metrolux/scene/affine.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/texture/texture_file.h"
#include "metrolux/util/checked.h"
#include "metrolux/util/error.h"
#include "metrolux/util/image_claim.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/util/log.h"

#include <tiny_gltf.h>

#include <climits>
#include <cstring>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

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

// Bounds of the node walk (check_hierarchy).
constexpr size_t kMaxGltfNodeDepth = 4096;
constexpr uint64_t kMaxGltfInstances = uint64_t(1) << 22;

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
  if (v.components <= 0 || csize <= 0)
    fail("{}: malformed glTF: accessor {} has an invalid type", g.path, accessor_index);
  int stride = acc.ByteStride(bv);
  if (stride <= 0) fail("{}: malformed glTF: accessor {} has an invalid byteStride", g.path, accessor_index);
  v.stride = size_t(stride);
  v.count = acc.count;
  // Every sum and product checked (util/checked.h): a byteOffset + byteStride * (count - 1)
  // that wraps past 2^64 must not pass the bounds check.
  const std::string what_overflow = fmt::format("{}: accessors[{}] ({}): byteOffset {} + byteStride {} x count {}",
                                                g.path, accessor_index, what, acc.byteOffset, v.stride, v.count);
  const size_t elem = size_t(v.components) * size_t(csize);
  const size_t view_end = add_or_fail(bv.byteOffset, bv.byteLength, what_overflow);
  const size_t begin = add_or_fail(bv.byteOffset, acc.byteOffset, what_overflow);
  const size_t end =
      v.count == 0 ? begin
                   : add_or_fail(add_or_fail(begin, mul_or_fail(v.stride, v.count - 1, what_overflow), what_overflow),
                                 elem, what_overflow);
  if (end > view_end || end > buf.data.size())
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
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        out[i] = *p;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        out[i] = s;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        std::memcpy(&out[i], p, 4);
        break;
      default:
        fail("{}: malformed glTF: index accessor {} has component type {}", g.path, accessor_index, v.component_type);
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
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&f[c], p + 4 * c, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          f[c] = float(p[c]) / 255.0f;
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t u;
          std::memcpy(&u, p + 2 * c, 2);
          f[c] = float(u) / 65535.0f;
          break;
        }
        default:
          fail("{}: {} accessor {} has component type {} (float, ubyte or ushort expected)", g.path, what,
               accessor_index, v.component_type);
      }
    }
    out[i] = {f[0], f[1]};
  }
  return out;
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

Wrap wrap_of(int gl_wrap) {
  switch (gl_wrap) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
      return Wrap::clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
      return Wrap::mirror;
    default:
      return Wrap::repeat;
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
    log::warn("{}: material '{}': image {} could not be decoded; the material uses its constant colour", g.path,
              material, tex.source);
    return ref;
  }
  if (texcoord != 0)
    log::warn("{}: material '{}': texture uses TEXCOORD_{}; only TEXCOORD_0 is read", g.path, material, texcoord);
  const std::string name =
      g.path + ": image " + std::to_string(tex.source) + (img.uri.empty() ? "" : " (" + img.uri + ")");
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
  m.bsdf = gltf_exact_bsdf(mat, base);
  if (base_map.valid()) {
    m.kd_map = base_map;
    if (pbr.metallicFactor >= 0.5) m.ks_map = base_map;
  }
  m.Le_map = emission_map;
  // Alpha (docs/DESIGN.md §2.8): MASK cuts at alphaCutoff, BLEND is a stochastic cutoff.
  if (mat.alphaMode == "MASK" || mat.alphaMode == "BLEND") {
    m.alpha = float(std::clamp(pbr.baseColorFactor[3], 0.0, 1.0));
    m.alpha_map = base_map;
    m.alpha_mode = mat.alphaMode == "MASK" ? AlphaMode::mask : AlphaMode::blend;
    m.alpha_cutoff = float(mat.alphaCutoff);
  }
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

  void camera(const tinygltf::Node& n, const Affine& world) {
    if (n.camera < 0 || size_t(n.camera) >= g.model.cameras.size() || scene.has_camera) return;
    const auto& cam = g.model.cameras[size_t(n.camera)];
    if (cam.type != "perspective") return;
    const std::string key = fmt::format("cameras[{}].perspective", n.camera);
    const double yfov_deg = cam.perspective.yfov * 180.0 / std::numbers::pi;
    if (!Camera::kFovRange.contains(float(yfov_deg)) || !finite_as_float(yfov_deg))
      fail("{}: key '{}.yfov': {} radians is not a usable field of view (must be in (0, pi))", g.path, key,
           cam.perspective.yfov);
    Camera c;
    c.eye = world.point({0, 0, 0});
    c.target = c.eye + normalize(world.vector({0, 0, -1}));
    c.up = normalize(world.vector({0, 1, 0}));
    c.fov_y_deg = float(yfov_deg);
    c.height = 512;
    if (cam.perspective.aspectRatio > 0) {
      const double w = 512 * cam.perspective.aspectRatio;
      if (!(w >= 0.5 && w <= double(Camera::kMaxImageSize)))
        fail("{}: key '{}.aspectRatio': {} gives an image width of {} pixels (must be in {})", g.path, key,
             cam.perspective.aspectRatio, w, Camera::kSizeRange.text());
      c.width = int(std::lround(w));
    } else {
      c.width = 512;
    }
    check_scene_camera(c, g.path, key + " (through the transform of the node carrying it)");
    scene.camera = c;
    scene.has_camera = true;
  }

  // KHR_lights_punctual on a node (docs/DESIGN.md §2.6, §2.7): a directional light becomes the
  // scene's sun, pointing along the node's -Z, its irradiance color * intensity (lux in the file,
  // taken as the scene's irradiance unit), the default angular diameter; a point or spot light a
  // PointLight at the node's origin (a spot along its -Z, the file's cone angles), its intensity
  // color * intensity (candela, taken as W/sr). `range` is ignored (no cut-off).
  void light(const tinygltf::Node& n, int node_index, const Affine& world) {
    const auto it = n.extensions.find("KHR_lights_punctual");
    if (it == n.extensions.end() || !it->second.IsObject() || !it->second.Has("light")) return;
    const std::string key = fmt::format("nodes[{}].extensions.KHR_lights_punctual.light", node_index);
    const tinygltf::Value& v = it->second.Get("light");
    if (!v.IsNumber() && !v.IsInt()) fail("{}: key '{}': expected a light index", g.path, key);
    const int index = v.GetNumberAsInt();
    if (index < 0 || size_t(index) >= g.model.lights.size())
      fail("{}: key '{}': light {} does not exist ({} lights)", g.path, key, index, g.model.lights.size());
    const tinygltf::Light& l = g.model.lights[size_t(index)];
    const std::string name = l.name.empty() ? fmt::format("lights[{}]", index) : "'" + l.name + "'";
    Rgb color{1.0f};
    if (l.color.size() == 3) color = Rgb{float(l.color[0]), float(l.color[1]), float(l.color[2])};
    const Rgb E = color * float(l.intensity);
    if (l.type == "point" || l.type == "spot") {
      PointLight p;
      p.name = g.path + ": light " + name;
      p.position = world.point({0, 0, 0});
      p.intensity = E;  // candela, taken as W/sr
      p.spot = l.type == "spot";
      if (p.spot) {
        p.axis = world.vector({0, 0, -1});
        p.inner_deg = float(l.spot.innerConeAngle * 180.0 / std::numbers::pi);
        p.outer_deg = float(l.spot.outerConeAngle * 180.0 / std::numbers::pi);
      }
      if (!(max_component(E) > 0)) {
        log::warn("{}: {} light {} has zero intensity; ignored", g.path, l.type, name);
        return;
      }
      check_point_light(p);
      scene.point_lights.push_back(p);
      return;
    }
    if (l.type != "directional") {
      log::warn("{}: KHR_lights_punctual light {} of type '{}' is not supported; ignored", g.path, name, l.type);
      return;
    }
    const Vec3 toward = -world.vector({0, 0, -1});
    if (!(max_component(E) > 0) || !is_finite(E) || E.r < 0 || E.g < 0 || E.b < 0 || !(length(toward) > 0) ||
        !is_finite(toward)) {
      log::warn("{}: directional light {}: zero, negative or non-finite intensity or direction; ignored", g.path, name);
      return;
    }
    if (scene.sun) {
      log::warn("{}: directional light {}: the scene has a sun already (one sun is used); ignored", g.path, name);
      return;
    }
    scene.sun = Sun{normalize(toward), E, kDefaultSunDiameterDeg};
  }

  // The hierarchy below `roots`, walked with an explicit stack (no recursion: 50,000 nested
  // nodes are no stack overflow); a node met again on its own path is a cycle.
  void walk(const std::vector<int>& roots) {
    struct Item {
      int index;
      Affine world;
      size_t depth;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Affine{}, 0});
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      const auto& n = g.model.nodes[size_t(item.index)];
      const Affine world = item.world * node_transform(n);
      if (n.mesh >= 0)
        for (const auto& prim : g.model.meshes[size_t(n.mesh)].primitives) primitive(prim, world);
      camera(n, world);
      light(n, item.index, world);
      for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back({*it, world, item.depth + 1});
    }
  }
};

// Every accessor a triangle primitive reads (POSITION, NORMAL, indices) lies inside its buffer
// view and buffer (view_of, overflow-checked), before the hierarchy's size is estimated from
// their counts and before anything is read.
void check_accessors(const GltfContext& g) {
  for (const auto& mesh : g.model.meshes)
    for (const auto& prim : mesh.primitives) {
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
        continue;
      for (const char* attribute : {"POSITION", "NORMAL"})
        if (auto it = prim.attributes.find(attribute); it != prim.attributes.end()) view_of(g, it->second, attribute);
      if (prim.indices >= 0) view_of(g, prim.indices, "indices");
    }
}

// Triangles one primitive gives (from the accessor counts, before reading anything).
uint64_t primitive_triangles(const tinygltf::Model& model, const tinygltf::Primitive& prim) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  int accessor = prim.indices;
  if (accessor < 0) {
    auto it = prim.attributes.find("POSITION");
    accessor = it == prim.attributes.end() ? -1 : it->second;
  }
  if (accessor < 0 || size_t(accessor) >= model.accessors.size()) return 0;
  const uint64_t count = model.accessors[size_t(accessor)].count;
  if (mode == TINYGLTF_MODE_TRIANGLES) return count / 3;
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) return count > 2 ? count - 2 : 0;
  return 0;
}

uint64_t saturating_add(uint64_t a, uint64_t b) { return checked_add(a, b).value_or(UINT64_MAX); }

// Checks the hierarchy below `roots` before anything is built: indices in range, no cycle, depth
// at most kMaxGltfNodeDepth, at most kMaxGltfInstances node instances (a DAG whose nodes share
// children is walked once per path: fan-out 2 over 40 levels is 2^40 instances), and the
// instanced triangles within the memory budget. Counted per node once (memoised, iterative
// post-order), so this costs O(nodes + edges) whatever the DAG multiplies out to.
void check_hierarchy(const std::string& path, const tinygltf::Model& model, const std::vector<int>& roots) {
  const auto& nodes = model.nodes;
  auto check_index = [&](int index, const std::string& where) {
    if (index < 0 || size_t(index) >= nodes.size())
      fail("{}: malformed glTF: key '{}': node index {} out of range ({} nodes)", path, where, index, nodes.size());
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].mesh >= 0 && size_t(nodes[i].mesh) >= model.meshes.size())
      fail("{}: malformed glTF: key 'nodes[{}].mesh': mesh index {} out of range", path, i, nodes[i].mesh);
    for (int c : nodes[i].children) check_index(c, fmt::format("nodes[{}].children", i));
  }
  std::vector<uint64_t> mesh_triangles(model.meshes.size(), 0);
  for (size_t m = 0; m < model.meshes.size(); ++m)
    for (const auto& prim : model.meshes[m].primitives)
      mesh_triangles[m] = saturating_add(mesh_triangles[m], primitive_triangles(model, prim));
  // state: 0 unvisited, 1 on the current path, 2 done; instances/triangles of the subtree below.
  std::vector<uint8_t> state(nodes.size(), 0);
  std::vector<uint64_t> instances(nodes.size(), 0), triangles(nodes.size(), 0);
  std::vector<uint32_t> height(nodes.size(), 0);
  struct Frame {
    int node;
    size_t next_child;
  };
  std::vector<Frame> stack;
  uint64_t total_instances = 0, total_triangles = 0;
  for (int root : roots) {
    check_index(root, "scenes.nodes");
    if (state[size_t(root)] == 0) {
      stack.push_back({root, 0});
      state[size_t(root)] = 1;
    }
    while (!stack.empty()) {
      Frame& f = stack.back();
      const auto& n = nodes[size_t(f.node)];
      if (stack.size() > kMaxGltfNodeDepth)
        fail("{}: the node hierarchy is more than {} levels deep: refused", path, kMaxGltfNodeDepth);
      if (f.next_child < n.children.size()) {
        const int c = n.children[f.next_child++];
        if (state[size_t(c)] == 1)
          fail("{}: malformed glTF: the node hierarchy has a cycle (through node {})", path, c);
        if (state[size_t(c)] == 0) {
          state[size_t(c)] = 1;
          stack.push_back({c, 0});
        }
        continue;
      }
      const size_t i = size_t(f.node);
      uint64_t inst = 1, tris = n.mesh >= 0 ? mesh_triangles[size_t(n.mesh)] : 0;
      uint32_t h = 0;
      for (int c : n.children) {
        inst = saturating_add(inst, instances[size_t(c)]);
        tris = saturating_add(tris, triangles[size_t(c)]);
        h = std::max(h, height[size_t(c)] + 1);
      }
      instances[i] = inst;
      triangles[i] = tris;
      height[i] = h;
      state[i] = 2;
      stack.pop_back();
    }
    if (height[size_t(root)] + 1 > kMaxGltfNodeDepth)
      fail("{}: the node hierarchy is more than {} levels deep: refused", path, kMaxGltfNodeDepth);
    total_instances = saturating_add(total_instances, instances[size_t(root)]);
    total_triangles = saturating_add(total_triangles, triangles[size_t(root)]);
  }
  if (total_instances > kMaxGltfInstances)
    fail(
        "{}: the node hierarchy instances {} nodes (nodes that share children are repeated once per path), more "
        "than the {} allowed: refused",
        path, total_instances == UINT64_MAX ? std::string("more than 2^64") : std::to_string(total_instances),
        kMaxGltfInstances);
  // About 64 bytes per instanced triangle while loading (3 corners, positions and normals, the
  // material id and the merged copy).
  const uint64_t bytes = checked_mul<uint64_t>(total_triangles, 64).value_or(UINT64_MAX);
  require_memory(bytes, fmt::format("{}: {} instanced triangles", path, total_triangles));
}

// The glTF's buffers named by uri, by file identity, with the byteLength each declares: a buffer
// file is read only up to that length (a 44-byte buffer whose uri names a 2.5 GB file is refused
// before reading). The JSON is read with nlohmann first (a .glb's JSON chunk); anything it cannot
// read is left to tinygltf to report.
std::map<std::pair<uint64_t, uint64_t>, uint64_t> buffer_limits(const std::string& path, const std::string& bytes,
                                                                bool binary) {
  std::map<std::pair<uint64_t, uint64_t>, uint64_t> limits;
  std::string_view text = bytes;
  if (binary) {
    if (bytes.size() < 20) return limits;
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    if (length > bytes.size() - 20) return limits;
    text = std::string_view(bytes).substr(20, length);
  }
  nlohmann::json root = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!root.is_object() || !root.contains("buffers") || !root["buffers"].is_array()) return limits;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  for (const auto& b : root["buffers"]) {
    if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string() || !b.contains("byteLength") ||
        !b["byteLength"].is_number())
      continue;
    const std::string uri = b["uri"].get<std::string>();
    if (uri.rfind("data:", 0) == 0) continue;
    const auto length = checked_cast<uint64_t>(b["byteLength"].get<double>());
    const auto id = file_identity(dir.empty() ? uri : dir + "/" + uri);
    if (!length || !id) continue;
    auto [it, inserted] = limits.emplace(std::pair{id->device, id->inode}, *length);
    if (!inserted) it->second = std::max(it->second, *length);
  }
  return limits;
}

// tinygltf's file and image callbacks: files through util/input_file.h, images checked before
// decoding. Errors are kept (tinygltf only reports a bool) and thrown after it returns.
struct GltfIo {
  std::string path;
  tinygltf::Model* model = nullptr;
  std::map<std::pair<uint64_t, uint64_t>, uint64_t> buffer_limits;
  std::string error;

  static bool exists(const std::string& file, void*) { return file_identity(file).has_value(); }
  static std::string expand(const std::string& file, void*) { return file; }  // no ~ or $VAR expansion
  static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
    auto* io = static_cast<GltfIo*>(user);
    try {
      uint64_t cap = input_limit_bytes();
      if (const auto id = file_identity(file)) {
        auto it = io->buffer_limits.find({id->device, id->inode});
        if (it != io->buffer_limits.end()) cap = it->second;
      }
      const std::string bytes = read_input_file(file, "glTF buffer or image file", cap);
      out->assign(bytes.begin(), bytes.end());
      return true;
    } catch (const Error& e) {
      if (io->error.empty()) io->error = e.what();
      if (err) *err = e.what();
      return false;
    }
  }
  static bool write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is not allowed while loading";
    return false;
  }
  static bool image(tinygltf::Image* img, const int index, std::string* err, std::string* warn, int req_w, int req_h,
                    const unsigned char* data, int size, void* user) {
    auto* io = static_cast<GltfIo*>(user);
    const std::string where = fmt::format("{}: images[{}]", io->path, index);
    try {
      if (img->bufferView >= 0) {
        // tinygltf hands the bytes of the bufferView over without checking that it lies inside
        // its buffer (it checked only the indices).
        const auto& bv = io->model->bufferViews[size_t(img->bufferView)];
        const auto& buf = io->model->buffers[size_t(bv.buffer)];
        const auto end = checked_add(bv.byteOffset, bv.byteLength);
        if (!end || *end > buf.data.size() || bv.byteLength > size_t(INT32_MAX))
          fail("{}: bufferView {} (byteOffset {}, byteLength {}) lies outside buffer {} ({} bytes)", where,
               img->bufferView, bv.byteOffset, bv.byteLength, bv.buffer, buf.data.size());
      }
      if (size <= 0) fail("{}: empty image data", where);
      check_encoded_image(where, data, size_t(size), 4);  // tinygltf decodes to RGBA
    } catch (const Error& e) {
      if (io->error.empty()) io->error = e.what();
      if (err) *err = e.what();
      return false;
    }
    return tinygltf::LoadImageData(img, index, err, warn, req_w, req_h, data, size, nullptr);
  }
};

}  // namespace

Scene load_gltf(const std::string& path) {
  const bool binary = lower_extension(path) == ".glb";
  // tinygltf takes a 32-bit length.
  const std::string bytes = read_input_file(path, "glTF file", std::min<uint64_t>(input_limit_bytes(), UINT32_MAX));
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  GltfIo io{path, &model, buffer_limits(path, bytes, binary), {}};
  loader.SetFsCallbacks({&GltfIo::exists, &GltfIo::expand, &GltfIo::read, &GltfIo::write, &io});
  loader.SetImageLoader(&GltfIo::image, &io);
  std::string err, warn;
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  bool ok = binary
                ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              unsigned(bytes.size()), base_dir)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir);
  if (!io.error.empty()) fail("{}: cannot load glTF: {}", path, io.error);
  if (!ok || !err.empty()) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    fail("{}: cannot load glTF (malformed file or missing buffer): {}", path, err.empty() ? "unknown error" : err);
  }
  if (!warn.empty()) log::warn("{}: {}", path, warn);

  GltfContext g{path, model};
  Scene scene;
  scene.name = path;
  for (size_t i = 0; i < model.materials.size(); ++i)
    scene.materials.push_back(convert_material(g, scene, model.materials[i], i));
  Walker walker{g, scene, uint32_t(scene.materials.size())};

  std::vector<int> roots;
  if (!model.scenes.empty()) {
    int s = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
    roots = model.scenes[size_t(s)].nodes;
  } else {
    std::vector<bool> is_child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(int(i));
    if (roots.empty() && !model.nodes.empty()) fail("{}: malformed glTF: the node hierarchy has a cycle", path);
  }
  check_accessors(g);
  check_hierarchy(path, model, roots);
  walker.walk(roots);
  if (walker.skipped_primitives > 0)
    log::warn("{}: ignored {} point/line primitives (only triangles are rendered)", path, walker.skipped_primitives);
  if (walker.used_default) scene.materials.push_back(default_material());
  if (scene.mesh.triangles.empty()) fail("{}: glTF default scene has no triangles (empty mesh)", path);
  return scene;
}

}  // namespace metrolux
