#include "metrolux/world/world.h"

#include "metrolux/geometry/smooth_vertices.h"
#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/scene/lights.h"
#include "metrolux/util/log.h"

#include "metrolux/util/bit_count.h"
#include "metrolux/util/capacity_bytes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

namespace metrolux {

World::World(Scene scene, const WorldOptions& options) : scene_(std::move(scene)) {
  add_sky_enclosure(scene_);  // if the scene has a sky not yet made into geometry
  duplicates_dropped_ = drop_duplicate_triangles(scene_.mesh);
  TessellationOptions tessellation = options.tessellation;
  tessellation.unsplit_materials.insert(tessellation.unsplit_materials.end(), scene_.unsplit_materials.begin(),
                                        scene_.unsplit_materials.end());
  tess_stats_ = tessellate(scene_.mesh, tessellation);
  scene_scale_ = std::max(bounds_of(scene_.mesh).diagonal(), 1e-20f);
  pad_for_ray_caster(scene_.mesh);  // before anything keeps a pointer into it
  const auto& mesh = scene_.mesh;
  frames_.resize(mesh.triangle_count());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, frames_.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Vec3 p0 = mesh.vertex(i, 0);
      const Vec3 c = cross(mesh.vertex(i, 1) - p0, mesh.vertex(i, 2) - p0);
      const float len = length(c);
      frames_[i].area = 0.5f * len;
      frames_[i].normal = len > 0 ? c / len : Vec3{0, 0, 1};
    }
  });
  build_corner_normals();
  build_sky_emission();
  // METROLUX_TEXTURES=mean: every texture reduced to its mean, as before textures were looked up
  // per point (the A/B switch of the staircase comparison in docs/; alpha masks are ignored too).
  const char* textures_env = std::getenv("METROLUX_TEXTURES");
  if (!(textures_env && std::string_view(textures_env) == "mean")) textures_.build(scene_);
  caster_ = make_embree_caster(scene_.mesh, textures_.any_cut_out() ? &textures_ : nullptr);
  brdfs_ = std::make_unique<Brdfs>(scene_.materials);
  std::vector<bool> emits(frames_.size());
  for (size_t i = 0; i < emits.size(); ++i) emits[i] = material(i).is_emissive();
  open_area_ = OpenArea(mesh, *caster_, emits, scene_scale_, options.contacts);
  build_point_direct();
  build_portals();
  // The build's temporaries (tessellation, welding, the BVH builder, the contact classifier) are
  // freed by now; hand the heap they leave back to the system, so that it does not stay resident
  // under what the solver allocates next (glibc keeps freed heap memory otherwise).
  malloc_trim(0);
}

// The sky patches' source radiance (World::emission): (1/pi) int L(-w) cos(w, n) dw over the
// inward hemisphere, estimated once with kSkyEmissionSamples stratified samples of the
// environment's own distribution (the same for every patch, so deterministic), with a floor of
// 1e-3 of the largest so that no patch that sends light into the scene is never chosen (the
// weights only choose sources: the shooting estimator divides by them, docs/DESIGN.md §2.6).
void World::build_sky_emission() {
  const Environment* env = environment();
  if (!env) return;
  sky_environment_share_ = env->uniform() ? 0.0f : 0.75f;
  std::vector<uint32_t> sky;
  for (size_t p = 0; p < patch_count(); ++p)
    if (is_sky(p)) sky.push_back(static_cast<uint32_t>(p));
  if (sky.empty()) return;
  constexpr int kSide = 64;                   // kSkyEmissionSamples = 64 x 64
  std::vector<std::pair<Vec3, Rgb>> samples;  // d, L(d) / pdf(d)
  samples.reserve(kSide * kSide);
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) {
      float pdf = 0;
      const Vec3 d = env->sample((i + 0.5f) / kSide, (j + 0.5f) / kSide, pdf);
      if (pdf > 0) samples.push_back({d, env->radiance(d) / pdf});
    }
  const float inv_n = 1.0f / static_cast<float>(kSide * kSide);
  std::vector<Rgb> Le(sky.size(), Rgb{0.0f});
  float largest = 0;
  for (size_t k = 0; k < sky.size(); ++k) {
    const Vec3 n = patch_normal(sky[k]) * (material(sky[k]).emits_from(true) ? 1.0f : -1.0f);
    Rgb sum{0.0f};
    for (const auto& [d, weight] : samples) sum += weight * std::max(0.0f, -dot(d, n));
    Le[k] = sum * (inv_n * kInvPi);
    largest = std::max(largest, luminance(Le[k]));
  }
  const Rgb mean = env->mean_radiance();
  const float floor_lum = 1e-3f * largest;
  for (size_t k = 0; k < sky.size(); ++k) {
    Rgb L = Le[k];
    if (!(luminance(L) >= floor_lum)) L = mean * (floor_lum / std::max(luminance(mean), 1e-30f));
    if (env->uniform()) L = mean;  // exact: the uniform sky as before
    sky_emission_.push_back({sky[k], L});
  }
}

// The "first shot" of the point and spot lights (docs/DESIGN.md §2.7): per side and light, the
// mean over k x k stratified points of the side's triangle that are open (world/open_area.h) of
// rho(cos)/pi * I(w) cos / r^2 with a shadow ray each, rho the side's directional albedo tinted by
// its texture's mean. k = clamp(ceil(4 s / (d tan c)), 4, 32), s the patch's size (sqrt area), d
// its centroid's distance to the light and c the spot's outer angle (45 degrees for a point
// light): a patch large against the light's footprint on it gets more points, so that a narrow
// cone is not missed. Deterministic (fixed points); in parallel over patches.
void World::build_point_direct() {
  const auto& lights = scene_.point_lights;
  if (lights.empty()) return;
  point_direct_.assign(2 * patch_count(), Rgb{0.0f});
  tbb::parallel_for(tbb::blocked_range<size_t>(0, patch_count(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p < r.end(); ++p) {
      if (is_sky(p)) continue;
      const PatchGeometry g = patch(p);
      const uint32_t mat = material_id(p);
      const Vec3 centroid = g.point(1.0f / 3.0f, 1.0f / 3.0f);
      const float size = std::sqrt(std::max(g.area, 0.0f));
      for (bool front : {true, false}) {
        const size_t s = side_index(p, front);
        const Vec3 n = front ? g.normal : -g.normal;
        Rgb sum{0.0f};
        for (const PointLight& light : lights) {
          const float d = std::max(length(light.position - centroid), 1e-20f);
          const float tan_c = std::tan(std::min(light.spot ? light.outer_deg : 45.0f, 80.0f) * kPi / 180.0f);
          const int k = static_cast<int>(std::clamp(std::ceil(4.0f * size / (d * tan_c)), 4.0f, 32.0f));
          Rgb part{0.0f};
          int open = 0;
          for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j) {
              const float su = std::sqrt((i + 0.5f) / k), v = (j + 0.5f) / k;
              const float b1 = su * (1.0f - v), b2 = su * v;
              if (!open_area_.open(s, b1, b2)) continue;
              ++open;
              const Vec3 x = g.point(b1, b2);
              const Vec3 dx = light.position - x;
              const float r2 = dot(dx, dx);
              if (!(r2 > 0)) continue;
              const Vec3 wi = dx / std::sqrt(r2);
              const float cos_x = dot(wi, n);
              if (!(cos_x > 0)) continue;
              const Rgb I = light.intensity_toward(-wi);
              if (is_black(I)) continue;
              Ray ray;
              ray.org = offset_origin(x, n, wi, scene_scale_);
              ray.dir = light.position - ray.org;
              ray.tnear = 0.0f;
              ray.tfar = 0.9999f;
              if (caster_->occluded(ray)) continue;
              Rgb rho = brdfs_->rho(mat, cos_x);
              if (textures_.textured()) rho = rho + brdfs_->material(mat).kd * (textures_.patch_tint(p).kd - Rgb{1.0f});
              part += rho * I * (cos_x / r2 * kInvPi);
            }
          if (open > 0) sum += part / static_cast<float>(open);
        }
        point_direct_[s] = sum;
      }
    }
  });
}

Rgb World::sky_emission(size_t patch) const {
  auto it = std::lower_bound(sky_emission_.begin(), sky_emission_.end(), static_cast<uint32_t>(patch),
                             [](const std::pair<uint32_t, Rgb>& e, uint32_t p) { return e.first < p; });
  return it != sky_emission_.end() && it->first == patch ? it->second : material(patch).Le;
}

float World::sky_distance(Vec3 p, Vec3 d) const {
  // |p + t d - c| = R, the positive root: t = -b + sqrt(b^2 - (|p-c|^2 - R^2)), b = d.(p-c).
  const Vec3 o = p - scene_.sky_center;
  const float R = scene_.sky_clear_radius;
  const float b = dot(d, o);
  const float c = dot(o, o) - R * R;
  const float disc = b * b - c;
  return disc > 0 ? std::max(0.0f, -b + std::sqrt(disc)) : 0.0f;
}

// Portal k's inside (docs/DESIGN.md §2.9): from 4 x 4 points of it, 4 cosine rays into each
// side; the side from which fewer reach the sky (or nothing) is the interior. A warning if both
// sides see the sky as often (a portal not in an opening, or floating outside).
Vec3 World::inward_normal(const Portal& portal) const {
  const Vec3 n = portal.normal();
  int escaped[2] = {0, 0};
  const float push = 1e-4f * scene_scale_;
  for (int side = 0; side < 2; ++side) {
    const Vec3 ns = side == 0 ? n : -n;
    const Frame frame(ns);
    for (int i = 0; i < 16; ++i) {
      const Vec3 p = portal.corner + portal.edge1 * ((i % 4 + 0.5f) / 4) + portal.edge2 * ((i / 4 + 0.5f) / 4);
      for (int j = 0; j < 4; ++j) {
        const Vec3 d = frame.to_world(sample_cosine_hemisphere((j + 0.5f) / 4, (i * 4 + j + 0.5f) / 64));
        Hit hit;
        if (!caster_->intersect(Ray{p + ns * push, d}, hit) || is_sky(hit.prim)) ++escaped[side];
      }
    }
  }
  if (escaped[0] == escaped[1])
    log::warn(
        "{}: as many probe rays reach the sky from both sides ({} of 64); is it in an opening? Its inside is "
        "taken as the side its corners turn counter-clockwise about",
        portal.name, escaped[0]);
  return escaped[0] <= escaped[1] ? n : -n;
}

// The portals as the solver shoots through them, and the sky patches' weight factor: the power
// entering through the portals (A_k (1/N) sum over the environment's own samples of
// Lum(L/pdf) cos, without occlusion) over the enclosure's sum of pi A_j Lum(L_j).
void World::build_portals() {
  const Environment* env = environment();
  if (!env || scene_.portals.empty()) return;
  std::vector<SkyPortals::PortalFrame> frames;
  for (const Portal& p : scene_.portals)
    frames.push_back(SkyPortals::frame_of(p.corner, p.edge1, p.edge2, inward_normal(p)));
  std::vector<SkyPortals::Face> faces;
  double enclosure = 0;
  for (size_t p = 0; p < patch_count(); ++p) {
    if (!is_sky(p)) continue;
    // The side that faces the scene (the enclosure is convex around sky_center).
    const bool front = dot(patch_normal(p), scene_.sky_center - mesh().vertex(p, 0)) > 0;
    const Vec3 n_out = front ? -patch_normal(p) : patch_normal(p);
    faces.push_back({n_out, dot(n_out, mesh().vertex(p, 0)), static_cast<uint32_t>(p),
                     static_cast<uint32_t>(side_index(p, front))});
    enclosure += kPi * patch_area(p) * std::max(0.0f, luminance(sky_emission(p)));
  }
  constexpr int kSide = 64;
  double entering = 0;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) {
      float pdf = 0;
      const Vec3 d = env->sample((i + 0.5f) / kSide, (j + 0.5f) / kSide, pdf);
      if (!(pdf > 0)) continue;
      const double L = luminance(env->radiance(d)) / pdf;
      for (const auto& f : frames) entering += f.area * L * std::max(0.0f, -dot(d, f.n_in));
    }
  entering /= kSide * kSide;
  portal_share_ = 1.0f - std::clamp(scene_.portal_fallback, 0.0f, 1.0f);
  sky_source_scale_ =
      enclosure > 0 ? static_cast<float>(std::min(1.0, entering / enclosure + scene_.portal_fallback)) : 1.0f;
  if (!(sky_source_scale_ > 0)) sky_source_scale_ = 1.0f;
  portals_ = SkyPortals(std::move(frames), std::move(faces));
}

std::vector<float> World::open_areas(bool front) const {
  std::vector<float> out(frames_.size());
  for (size_t p = 0; p < out.size(); ++p) out[p] = open_area_of(side_index(p, front));
  return out;
}

namespace {
bool valid_normal(Vec3 n) {
  const float len = length(n);
  return std::isfinite(len) && len > 0.5f && len < 2.0f;
}
}  // namespace

void World::build_corner_normals() {
  const TriangleMesh& mesh = scene_.mesh;
  const size_t nt = mesh.triangle_count();
  bool all_given = mesh.has_normals();
  for (size_t t = 0; t < nt && all_given; ++t)
    for (uint32_t v : mesh.triangles[t]) all_given = all_given && valid_normal(mesh.normals[v]);
  std::vector<Vec3> smooth_normal;
  SmoothVertices smooth;
  if (!all_given) {  // the smooth-vertex normals the missing ones are taken from
    smooth = build_smooth_vertices(mesh, kDefaultCreaseAngleDeg);
    smooth_normal.assign(smooth.vertex_count(), Vec3{});
    for (size_t t = 0; t < nt; ++t) {
      const Vec3 n = mesh.cross_normal(t);  // length 2A: area weighting
      if (!is_finite(n)) continue;
      for (uint32_t sv : smooth.corners[t]) smooth_normal[sv] += n;
    }
  }
  smooth_bits_.clear();
  smooth_rank_.clear();
  corner_normals_.clear();
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 ng = frames_[t].normal;
    std::array<Vec3, 3> corners;
    bool flat = true;
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = mesh.triangles[t][c];
      const bool given = mesh.has_normals() && valid_normal(mesh.normals[v]);
      Vec3 n = given ? mesh.normals[v] : smooth_normal[smooth.corners[t][c]];
      const float len = length(n);
      n = len > 0 && std::isfinite(len) ? n / len : ng;
      corners[c] = n;
      // A smoothed normal of a flat region is the geometric one up to rounding. A mesh that gives
      // normals keeps every patch's corners (shading exactly as its author's normals say).
      flat = flat && !mesh.has_normals() && !given && dot(n, ng) >= kFlatCornerCos;
    }
    if (flat) continue;
    if (smooth_bits_.empty()) smooth_bits_.assign((nt + 63) / 64, 0);
    smooth_bits_[t / 64] |= uint64_t{1} << (t % 64);
    corner_normals_.push_back(corners);
  }
  corner_normals_.shrink_to_fit();
  if (smooth_bits_.empty()) return;
  smooth_rank_.resize(smooth_bits_.size());
  uint32_t rank = 0;
  for (size_t w = 0; w < smooth_bits_.size(); ++w) {
    smooth_rank_[w] = rank;
    rank += bit_count(smooth_bits_[w]);
  }
}

size_t World::frame_bytes() const { return capacity_bytes(frames_); }
size_t World::shading_normal_bytes() const {
  return capacity_bytes(smooth_bits_) + capacity_bytes(smooth_rank_) + capacity_bytes(corner_normals_);
}

Vec3 World::shading_normal(size_t patch, float b1, float b2) const {
  const Vec3 ng = frames_[patch].normal;
  if (smooth_bits_.empty()) return ng;
  const uint64_t word = smooth_bits_[patch / 64], below = (uint64_t{1} << (patch % 64)) - 1;
  if (!((word >> (patch % 64)) & 1)) return ng;
  const auto& c = corner_normals_[smooth_rank_[patch / 64] + bit_count(word & below)];
  Vec3 n = c[0] * (1 - b1 - b2) + c[1] * b1 + c[2] * b2;
  const float len = length(n);
  if (!(len > 1e-6f) || !std::isfinite(len)) return ng;
  n = n / len;
  return dot(n, ng) < 0 ? -n : n;
}

}  // namespace metrolux
