#include "metrolux/io/bake.h"

#include "metrolux/util/atomic_file.h"
#include "metrolux/image/formats.h"  // encode_srgb8
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/path.h"
#include "metrolux/util/version.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <map>
#include <tuple>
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

namespace {

// Level 0 of a texture as an 8-bit sRGB PNG (linear texels clamped to [0, 1]); with the
// coverage `alpha` per texel as its alpha channel if it is not empty.
std::string texture_png(const Texture& t, const std::vector<float>& alpha) {
  Image image(t.width(), t.height());
  for (int y = 0; y < t.height(); ++y)
    for (int x = 0; x < t.width(); ++x) image.at(x, y) = t.texel(0, x, y, Wrap::clamp, Wrap::clamp).rgb;
  return alpha.empty() ? encode_png(image, PngOptions{}) : encode_png_with_alpha(image, alpha, PngOptions{});
}

// The coverage of cut-out material m at each texel centre of its kd texture t (the alpha map's
// alpha channel, or its red channel, times Material::alpha); empty if m is not cut out or has no
// alpha map (then its coverage is the constant m.alpha), or if the alpha map's UV transform is
// not the kd map's (the bake then stays opaque, with a warning).
std::vector<float> texel_coverage(const Material& m, const Texture& t, const TextureSet& textures) {
  if (!m.is_cut_out() || !m.alpha_map.valid() || size_t(m.alpha_map.id) >= textures.size()) return {};
  const TextureRef& ref = m.alpha_map;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      if (ref.transform.m[r][c] != m.kd_map.transform.m[r][c]) {
        log::warn("bake: material '{}': its alpha map's UV transform is not its base colour's; baked opaque", m.name);
        return {};
      }
  const Texture& a = textures[ref.id];
  std::vector<float> alpha(size_t(t.width()) * size_t(t.height()));
  for (int y = 0; y < t.height(); ++y)
    for (int x = 0; x < t.width(); ++x) {
      const Vec2 uv{(float(x) + 0.5f) / float(t.width()), (float(y) + 0.5f) / float(t.height())};
      const Rgba v = a.sample(uv, 0.0f, ref.wrap_u, ref.wrap_v);
      alpha[size_t(y) * size_t(t.width()) + size_t(x)] = m.alpha * (a.has_alpha() ? v.a : v.rgb.r);
    }
  return alpha;
}

// The light of the textured groups' sides, smoothed to the smooth vertices (empty where no
// group is textured), and each bake texture's UV transform.
struct TexturedLight {
  std::vector<Rgb> front, back;
  std::vector<UvTransform> transform;  // per BakeMesh::textures entry
};

// Marks the groups of `out` that are textured (BakeGroup::texture, base_color_factor; the
// textures appended to out.textures once each) and computes their sides' light.
TexturedLight textured_light(const TriangleMesh& mesh, const std::vector<Material>& materials,
                             const SmoothVertices& smooth, const std::vector<Rgb>& front_radiance,
                             const std::vector<Rgb>& back_radiance, const BakeOptions& options,
                             const std::vector<float>& front_weights, const std::vector<float>& back_weights,
                             BakeMesh& out) {
  TexturedLight light;
  if (!options.textures || !mesh.has_uvs()) return light;
  // (kd texture, alpha texture or -1, transform) -> index
  std::map<std::tuple<int32_t, int32_t, std::array<float, 6>>, int> texture_of;
  bool any = false;
  for (BakeGroup& g : out.groups) {
    const Material& m = materials[g.material_id];
    if (!m.kd_map.valid() || size_t(m.kd_map.id) >= options.textures->size()) continue;
    const Texture& t = (*options.textures)[m.kd_map.id];
    const TextureRef& ref = m.kd_map;
    const std::array<float, 6> xf = {ref.transform.m[0][0], ref.transform.m[0][1], ref.transform.m[0][2],
                                     ref.transform.m[1][0], ref.transform.m[1][1], ref.transform.m[1][2]};
    const std::vector<float> coverage = texel_coverage(m, t, *options.textures);
    const int32_t alpha_id = coverage.empty() ? -1 : m.alpha_map.id;
    auto [it, added] = texture_of.try_emplace({ref.id, alpha_id, xf}, int(out.textures.size()));
    if (added) {
      out.textures.push_back({t.name(), texture_png(t, coverage), ref.wrap_u, ref.wrap_v});
      light.transform.push_back(ref.transform);
    }
    g.texture = it->second;
    if (m.is_cut_out() && (!coverage.empty() || !m.alpha_map.valid())) {
      g.alpha_mode = m.alpha_mode;
      g.alpha_cutoff = m.alpha_cutoff;
      g.alpha_factor = coverage.empty() ? m.alpha : 1.0f;
    }
    const Rgb mean = t.mean().rgb;
    for (int c = 0; c < 3; ++c) g.base_color_factor[c] = mean[c] > 0 ? std::clamp(m.kd[c] / mean[c], 0.0f, 1.0f) : 0.0f;
    any = true;
  }
  if (!any) return light;
  const size_t nt = mesh.triangle_count();
  if (!options.reflectance.empty() && options.reflectance.size() != nt)
    fail("bake: {} patch reflectances for {} triangles", options.reflectance.size(), nt);
  if (!options.emission_tint.empty() && options.emission_tint.size() != nt)
    fail("bake: {} patch emission tints for {} triangles", options.emission_tint.size(), nt);
  std::vector<Rgb> front(nt), back(nt);
  for (size_t t = 0; t < nt; ++t) {
    const Material& m = materials[mesh.material_ids.empty() ? 0u : mesh.material_ids[t]];
    const Rgb rho = options.reflectance.empty() ? m.kd + m.ks : options.reflectance[t];
    auto side_light = [&](Rgb L, bool front_side) {
      const Rgb tint = options.emission_tint.empty() ? Rgb(1.0f) : options.emission_tint[t];
      const Rgb Le = m.emits_from(front_side) ? m.Le * tint : Rgb(0.0f);
      Rgb out_light = Le;
      for (int c = 0; c < 3; ++c)
        if (rho[c] > 0) out_light[c] += std::max(0.0f, L[c] - Le[c]) / rho[c];
      return out_light;
    };
    front[t] = side_light(front_radiance[t], true);
    back[t] = side_light(back_radiance[t], false);
  }
  light.front = average_to_vertices(mesh, smooth, front, front_weights);
  light.back = average_to_vertices(mesh, smooth, back, back_weights);
  return light;
}

}  // namespace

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

  const TexturedLight light =
      textured_light(mesh, materials, smooth, front_radiance, back_radiance, options, front_weights, back_weights, out);

  // Output vertex of (smooth vertex, side) within its group, made on first use; in a textured
  // group of (smooth vertex, mesh vertex, side), so that UV seams split.
  std::vector<uint32_t> id_of(2 * smooth.vertex_count(), UINT32_MAX);
  std::unordered_map<uint64_t, uint32_t> textured_id_of;
  auto vertex = [&](BakeGroup& g, uint32_t sv, uint32_t mv, bool front) {
    uint32_t* slot = &id_of[2 * sv + (front ? 0 : 1)];
    if (g.texture >= 0) {
      const uint64_t key = (uint64_t(sv) << 33) | (uint64_t(mv) << 1) | (front ? 0 : 1);
      slot = &textured_id_of.try_emplace(key, UINT32_MAX).first->second;
    }
    uint32_t& id = *slot;
    if (id == UINT32_MAX) {
      id = static_cast<uint32_t>(g.positions.size());
      g.positions.push_back(mesh.positions[smooth.position_index[sv]] * options.metres_per_unit);
      const Vec3 n = unit_or_z(normal_sum[sv][0], normal_sum[sv][1], normal_sum[sv][2]);
      g.normals.push_back(front ? n : -n);
      const Rgb L = non_negative((front ? radiance.front : radiance.back)[sv]);
      g.radiance.push_back(L);
      const Rgb shown = g.texture >= 0 ? non_negative((front ? light.front : light.back)[sv]) : L;
      if (g.texture >= 0) {
        g.light.push_back(shown);
        g.uvs.push_back(light.transform[size_t(g.texture)].apply(mesh.uvs[mv]));
      }
      const Rgb scaled = shown * out.radiance_scale;
      out.clipped_vertices += max_component(scaled) > 1.0f;
      g.colors.push_back(clamp01(L * out.radiance_scale));
    }
    return id;
  };
  for (size_t t = 0; t < nt; ++t) {
    if (group_of_material[material_of(t)] < 0) continue;
    BakeGroup& g = out.groups[group_of_material[material_of(t)]];
    const auto& c = smooth.corners[t];
    const auto& v = mesh.triangles[t];
    g.triangles.push_back({vertex(g, c[0], v[0], true), vertex(g, c[1], v[1], true), vertex(g, c[2], v[2], true)});
    g.triangles.push_back({vertex(g, c[0], v[0], false), vertex(g, c[2], v[2], false), vertex(g, c[1], v[1], false)});
  }
  return out;
}

namespace {

std::string ply_bytes(const BakeMesh& bake) {
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n"
         << "comment metrolux " << kVersion
         << " bake: outgoing radiance Le + Ld per vertex, both sides of every patch\n"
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

// Appends bytes to the buffer as a new buffer view (4-byte aligned); returns the view's index.
int add_buffer_view(tinygltf::Model& model, const void* data, size_t bytes, int target) {
  auto& buffer = model.buffers[0].data;
  buffer.resize((buffer.size() + 3) / 4 * 4);
  const size_t offset = buffer.size();
  buffer.resize(offset + bytes);
  if (bytes > 0) std::memcpy(buffer.data() + offset, data, bytes);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = bytes;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

// Appends float VEC2 data (TEXCOORD_0) and returns the accessor index.
int add_vec2_accessor(tinygltf::Model& model, const std::vector<Vec2>& data) {
  static_assert(sizeof(Vec2) == 8, "tightly packed float pairs");
  tinygltf::Accessor a;
  a.bufferView = add_buffer_view(model, data.data(), 8 * data.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = data.size();
  a.type = TINYGLTF_TYPE_VEC2;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

// Appends float VEC3 data to the buffer and returns the accessor index (min/max if asked).
int add_vec3_accessor(tinygltf::Model& model, const std::vector<Vec3>& data, bool with_bounds) {
  tinygltf::Accessor a;
  a.bufferView = add_buffer_view(model, data.data(), 12 * data.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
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

// A textured group's COLOR_0: min(1, light * radiance_scale).
std::vector<Rgb> light_colors(const BakeMesh& bake, const BakeGroup& g) {
  std::vector<Rgb> c(g.light.size());
  for (size_t i = 0; i < c.size(); ++i) c[i] = clamp01(g.light[i] * bake.radiance_scale);
  return c;
}

int gltf_wrap(Wrap w) {
  switch (w) {
    case Wrap::clamp:
      return TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    case Wrap::mirror:
      return TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
    default:
      return TINYGLTF_TEXTURE_WRAP_REPEAT;
  }
}

// The bake's textures as glTF images (PNG in a buffer view), samplers and textures; returns the
// glTF texture index of each BakeMesh::textures entry.
std::vector<int> add_textures(tinygltf::Model& model, const BakeMesh& bake) {
  std::vector<int> index;
  for (const BakeTexture& t : bake.textures) {
    tinygltf::Image image;
    image.name = std::filesystem::path(t.name).filename().string();
    image.mimeType = "image/png";
    image.bufferView = add_buffer_view(model, t.png.data(), t.png.size(), 0);
    model.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.wrapS = gltf_wrap(t.wrap_u);
    sampler.wrapT = gltf_wrap(t.wrap_v);
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = static_cast<int>(model.images.size() - 1);
    texture.sampler = static_cast<int>(model.samplers.size() - 1);
    model.textures.push_back(texture);
    index.push_back(static_cast<int>(model.textures.size() - 1));
  }
  return index;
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
  info["COLOR_0"] = tinygltf::Value(std::string(
      "linear min(1, radiance * radiance_scale); in textured primitives (TEXCOORD_0) min(1, light * radiance_scale), "
      "light = reflected radiance / patch reflectance + emission, so that base colour * COLOR_0 is the radiance"));
  info["_RADIANCE"] =
      tinygltf::Value(std::string("linear HDR outgoing radiance Le + Ld, scene radiance units, unscaled"));
  info["sides"] = tinygltf::Value(std::string("both sides of every patch; single-sided material, cull back faces"));
  tinygltf::Value::Object extras;
  extras["metrolux"] = tinygltf::Value(info);
  model.asset.extras = tinygltf::Value(extras);
  model.buffers.emplace_back();
  model.extensionsUsed.push_back("KHR_materials_unlit");

  const std::vector<int> gltf_texture_index = add_textures(model, bake);
  tinygltf::Scene scene;
  for (const auto& g : bake.groups) {
    if (g.triangles.empty()) continue;
    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = add_vec3_accessor(model, g.positions, true);
    primitive.attributes["NORMAL"] = add_vec3_accessor(model, g.normals, false);
    primitive.attributes["COLOR_0"] =
        add_vec3_accessor(model, as_vec3(g.texture >= 0 ? light_colors(bake, g) : g.colors), false);
    primitive.attributes["_RADIANCE"] = add_vec3_accessor(model, as_vec3(g.radiance), false);
    if (g.texture >= 0) primitive.attributes["TEXCOORD_0"] = add_vec2_accessor(model, g.uvs);
    {
      tinygltf::Accessor a;
      a.bufferView =
          add_buffer_view(model, g.triangles.data(), 12 * g.triangles.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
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
    if (g.texture >= 0) {
      material.pbrMetallicRoughness.baseColorFactor = {g.base_color_factor.r, g.base_color_factor.g,
                                                       g.base_color_factor.b, g.alpha_factor};
      material.pbrMetallicRoughness.baseColorTexture.index = gltf_texture_index[size_t(g.texture)];
      if (g.alpha_mode == AlphaMode::mask) {
        material.alphaMode = "MASK";
        material.alphaCutoff = g.alpha_cutoff;
      } else if (g.alpha_mode == AlphaMode::blend) {
        material.alphaMode = "BLEND";
      }
    }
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
    case BakeFormat::ply:
      bytes = ply_bytes(bake);
      break;
    case BakeFormat::gltf:
      bytes = gltf_bytes(bake, false);
      break;
    case BakeFormat::glb:
      bytes = gltf_bytes(bake, true);
      break;
  }
  write_file_atomically(path, bytes);  // temp file, checked, renamed (util/atomic_file.h)
}

}  // namespace metrolux
