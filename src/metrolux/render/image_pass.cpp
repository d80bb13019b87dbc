// The image pass (docs/DESIGN.md §8): the final gather (path tracer paths ended on the solution),
// or the smooth mode's direct light per camera sample, indirect main part interpolated over the
// mesh and glossy indirect term accumulated per G-buffer sample over the solver's iterations.
// See image_pass.h for the estimators.
#include "metrolux/render/image_pass.h"
#include "metrolux/util/timer.h"

#include "metrolux/render/direct.h"
#include "metrolux/render/surface_point.h"
#include "metrolux/util/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace metrolux {

namespace {

using Clock = SteadyClock;

// Independent seeds for the three estimators (SplitMix64 finaliser of seed + salt).
uint64_t derived_seed(uint64_t seed, uint64_t salt) {
  uint64_t z = seed + salt * 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
constexpr uint64_t kDirectSalt = 0, kDiffuseSalt = 1, kGlossySalt = 2, kGatherSalt = 3;

// The primary ray through film position (px, py); false if its direction is not finite.
bool primary_ray(const CameraRays& camera, float px, float py, Ray& ray) {
  ray.org = camera.eye;
  ray.dir = camera.direction(px, py);
  return is_finite(ray.dir);
}

PathTracerOptions gather_tracer_options(const ImagePassOptions& o) {
  PathTracerOptions t;
  t.max_depth = o.max_depth;
  return t;
}

}  // namespace

void ImagePassOptions::validate() const {
  check_bound("image.spp", spp, kSppRange);
  check_bound("image.passes", passes, kPassesRange);
  check_bound("image.direct_samples", direct_samples, kDirectSamplesRange);
  check_bound("image.glossy_spp", glossy_spp, kGlossySppRange);
  check_bound("image.gather", gather_rays, kGatherRaysRange);
  check_bound("image.gather_distance", gather_short_factor, kGatherDistanceRange);
  check_bound("image.image_noise", target_noise, kNoiseRange);
  check_bound("image.image_time", time_budget_seconds, kTimeRange);
}

ImagePass::ImagePass(const World& world, const Camera& camera, const ImagePassOptions& options)
    : world_(&world), camera_(camera), rays_(camera.rays()), options_(options), emitters_(world),
      tracer_(world, gather_tracer_options(options)) {
  if (camera.width <= 0 || camera.height <= 0)
    fail("image pass: image size must be positive (got {}x{})", camera.width, camera.height);
  options.validate();
  smooth_ = build_smooth_vertices(world.mesh(), options.crease_angle_deg);
  if (!options.gather) build_gbuffer();
}

ImagePass::~ImagePass() = default;

FilmOptions ImagePass::film_options(uint64_t seed, double from, double to) const {
  FilmOptions f;
  f.spp = options_.spp;
  f.passes = options_.passes;
  f.time_budget_seconds = options_.time_budget_seconds;
  f.target_noise = options_.target_noise;
  f.deadline = options_.deadline;
  f.adaptive = options_.adaptive;
  f.on_pass = options_.on_pass;
  f.seed = seed;
  f.threads = options_.threads;
  f.filter = options_.filter;
  f.cancel = options_.cancel;
  f.cancel_fill_spp = 1;  // a cancelled compose still gives a complete image
  if (options_.progress) {
    auto cb = options_.progress;
    f.progress = [cb, from, to](double x) { cb(from + (to - from) * x); };
  }
  return f;
}

// ---- glossy G-buffer ------------------------------------------------------------------------

void ImagePass::build_gbuffer() {
  const int n = options_.glossy_spp;
  if (n == 0) return;
  bool any_glossy = false;
  for (size_t p = 0; p < world_->patch_count() && !any_glossy; ++p) any_glossy = world_->material(p).is_glossy();
  if (!any_glossy) return;

  const int w = camera_.width, h = camera_.height;
  const int grid = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  const bool square = grid * grid == n;
  const uint64_t seed = derived_seed(options_.seed, kGlossySalt);
  std::vector<std::vector<GlossySample>> rows(static_cast<size_t>(h));
  auto do_rows = [&](const tbb::blocked_range<int>& r) {
    std::vector<int> perm(static_cast<size_t>(n));
    for (int y = r.begin(); y < r.end(); ++y) {
      for (int x = 0; x < w; ++x) {
        const auto pixel = static_cast<uint32_t>(static_cast<size_t>(y) * w + x);
        Rng rng(seed, pixel);
        if (!square) {  // n-rooks
          std::iota(perm.begin(), perm.end(), 0);
          for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.uniform_int(static_cast<uint32_t>(i + 1))]);
        }
        for (int s = 0; s < n; ++s) {
          const float jx = rng.uniform(), jy = rng.uniform();
          float ux = square ? (static_cast<float>(s % grid) + jx) / static_cast<float>(grid)
                            : (static_cast<float>(s) + jx) / static_cast<float>(n);
          float uy = square ? (static_cast<float>(s / grid) + jy) / static_cast<float>(grid)
                            : (static_cast<float>(perm[s]) + jy) / static_cast<float>(n);
          ux = std::min(ux, 0x1.fffffep-1f);
          uy = std::min(uy, 0x1.fffffep-1f);
          const float px = static_cast<float>(x) + 0.5f + filter_offset(options_.filter, ux);
          const float py = static_cast<float>(y) + 0.5f + filter_offset(options_.filter, uy);
          Ray ray;
          Hit hit;
          if (!primary_ray(rays_, px, py, ray) || !world_->caster().intersect(ray, hit)) continue;
          if (!world_->material(hit.prim).is_glossy()) continue;
          rows[y].push_back({static_cast<uint32_t>(side_index(hit.prim, hit.front)), pixel, -ray.dir, Rgbd{}});
        }
      }
    }
  };
  tbb::task_arena arena(options_.threads > 0 ? options_.threads : tbb::task_arena::automatic);
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, h, 2), do_rows); });
  size_t total = 0;
  for (const auto& r : rows) total += r.size();
  gbuffer_.reserve(total);
  for (const auto& r : rows) gbuffer_.insert(gbuffer_.end(), r.begin(), r.end());  // row-major order
}

Vec3 ImagePass::glossy_direction(const GlossySample& g) const {
  if (!options_.glossy_per_patch) return g.w_eye;
  const PatchGeometry& p = world_->patch(RadianceState::patch_of(g.side));
  const Vec3 to_eye = camera_.eye - p.point(1.0f / 3.0f, 1.0f / 3.0f);
  const float len = length(to_eye);
  return len > 0 ? to_eye / len : g.w_eye;
}

void ImagePass::on_iteration(const RadianceState& state, const IterationStats& stats) {
  if (stats.burn_in || stats.steps <= 0 || gbuffer_.empty()) return;
  std::lock_guard<std::mutex> lock(glossy_mutex_);
  const double steps = static_cast<double>(stats.steps);
  auto accumulate = [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      GlossySample& g = gbuffer_[i];
      Rgbd add;
      add += state.indirect_glossy_shape(g.side, glossy_direction(g));
      add *= steps;
      g.accumulator += add;
    }
  };
  // Each entry is updated by itself, so the result does not depend on the split. Small
  // G-buffers are cheaper serially than the cost of an arena.
  if (gbuffer_.size() < 32768) {
    accumulate(tbb::blocked_range<size_t>(0, gbuffer_.size()));
  } else {
    tbb::task_arena arena(options_.threads > 0 ? options_.threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, gbuffer_.size(), 4096), accumulate); });
  }
  glossy_steps_ += stats.steps;
  ++glossy_iterations_;
}

std::function<void(const RadianceState&, const IterationStats&)> ImagePass::iteration_callback() {
  return [this](const RadianceState& state, const IterationStats& stats) { on_iteration(state, stats); };
}

// ---- the parts ------------------------------------------------------------------------------

Image ImagePass::direct_image(ImagePassStats* stats) const {
  std::lock_guard<std::mutex> lock(direct_mutex_);
  if (direct_cache_) {
    if (stats) stats->direct_cached = true;
    return *direct_cache_;
  }
  const auto t0 = Clock::now();
  const World& world = *world_;
  const int direct_samples = options_.direct_samples;
  FilmResult r = render_film(camera_.width, camera_.height,
                             film_options(derived_seed(options_.seed, kDirectSalt), 0.0, 0.8),
                             [&](float px, float py, Rng& rng) -> Rgb {
                               Ray ray;
                               Hit hit;
                               if (!primary_ray(rays_, px, py, ray) || !world.caster().intersect(ray, hit))
                                 return Rgb{0.0f};
                               const SurfacePoint x = make_surface_point(world, hit);
                               return emitted_radiance(world, hit.prim, hit.front) +
                                      estimate_direct(world, emitters_, x, -ray.dir, rng, direct_samples);
                             });
  if (stats) {
    stats->direct_seconds = seconds_since(t0);
    stats->primary_rays += r.samples;
    stats->passes = r.passes;
    stats->camera_samples = r.samples;
    stats->noise = r.noise;
    stats->cancelled = stats->cancelled || r.cancelled;
  }
  if (!r.cancelled) direct_cache_ = r.image;
  return std::move(r.image);
}

VertexRadiance ImagePass::indirect_vertex_radiance(const RadianceState& state) const {
  const World& world = *world_;
  const size_t n = world.patch_count();
  std::vector<Rgb> front(n), back(n);
  for (size_t p = 0; p < n; ++p) {
    const SideState& f = state.side(side_index(p, true));
    const SideState& b = state.side(side_index(p, false));
    front[p] = options_.diffuse_from_total_Ld ? f.Ld : f.Ld_ind;
    back[p] = options_.diffuse_from_total_Ld ? b.Ld : b.Ld_ind;
  }
  VertexRadiance vr;
  vr.smooth = smooth_;
  vr.front = average_to_vertices(world.mesh(), smooth_, front, world.open_areas(true));
  vr.back = average_to_vertices(world.mesh(), smooth_, back, world.open_areas(false));
  return vr;
}

Image ImagePass::diffuse_indirect_image(const RadianceState& state, ImagePassStats* stats) const {
  const World& world = *world_;
  const VertexRadiance vr = indirect_vertex_radiance(state);
  FilmOptions fo = film_options(derived_seed(options_.seed, kDiffuseSalt), 0.8, 0.95);
  fo.time_budget_seconds = 0;  // a smooth, cheap term: one pass is plenty
  fo.deadline = {};
  fo.on_pass = nullptr;
  fo.target_noise = 0;
  fo.passes = 1;
  FilmResult r = render_film(camera_.width, camera_.height, fo,
                             [&](float px, float py, Rng&) -> Rgb {
                               Ray ray;
                               Hit hit;
                               if (!primary_ray(rays_, px, py, ray) || !world.caster().intersect(ray, hit))
                                 return Rgb{0.0f};
                               return vr.at(hit.prim, hit.front, hit.b1, hit.b2);
                             });
  if (stats) {
    stats->primary_rays += r.samples;
    stats->cancelled = stats->cancelled || r.cancelled;
  }
  return std::move(r.image);
}

Image ImagePass::glossy_image(const RadianceState& state, ImagePassStats* stats) const {
  Image image(camera_.width, camera_.height, Rgb{0.0f});
  std::lock_guard<std::mutex> lock(glossy_mutex_);
  const bool fallback = glossy_steps_ == 0;
  const double inv_spp = options_.glossy_spp > 0 ? 1.0 / options_.glossy_spp : 0.0;
  const double inv_steps = fallback ? 0.0 : 1.0 / static_cast<double>(glossy_steps_);
  for (const GlossySample& g : gbuffer_) {
    Rgb v;
    if (fallback) {
      v = state.difference_term(g.side, glossy_direction(g), /*indirect=*/true);
    } else {
      v = g.accumulator.to_rgb(inv_steps * state.glossy(g.side).C_ind);
    }
    if (is_finite(v)) image.pixels[g.pixel] += v * static_cast<float>(inv_spp);
  }
  if (stats) {
    stats->glossy_samples = gbuffer_.size();
    stats->glossy_steps = glossy_steps_;
    stats->glossy_iterations = glossy_iterations_;
    stats->glossy_fallback = fallback && !gbuffer_.empty();
  }
  return image;
}

Image ImagePass::gather_image(const RadianceState& state, ImagePassStats* stats) const {
  const auto t0 = Clock::now();
  const World& world = *world_;
  const SolutionGather gather(world, state, smooth_, options_.gather_short_factor);
  const int n = options_.gather_rays;
  FilmOptions fo = film_options(derived_seed(options_.seed, kGatherSalt), 0.0, 1.0);
  fo.compute_variance = options_.compute_variance;
  // One primary ray per camera sample serves the image and its direct part (the aux layer:
  // Le + the light the gather paths' first vertex receives straight from emitters).
  FilmResult r = render_film(camera_.width, camera_.height, fo,
                             [&](float px, float py, Rng& rng, Rgb& direct, const PixelSequence& seq) -> Rgb {
                               Ray ray;
                               Hit hit;
                               if (!primary_ray(rays_, px, py, ray) || !world.caster().intersect(ray, hit))
                                 return Rgb{0.0f};
                               const SurfacePoint x = make_surface_point(world, hit);
                               const Rgb Le = emitted_radiance(world, hit.prim, hit.front);
                               Rgb d{0.0f};
                               const Rgb reflected = gather_reflected_radiance(tracer_, &gather, x, -ray.dir, n, rng, &d,
                                                                             options_.pixel_strata ? &seq : nullptr);
                               direct = Le + d;
                               return Le + reflected;
                             });
  if (stats) {
    stats->seconds = seconds_since(t0);
    stats->indirect_seconds = stats->seconds;
    stats->primary_rays += r.samples;
    stats->passes = r.passes;
    stats->camera_samples = r.samples;
    stats->noise = r.noise;
    stats->cancelled = stats->cancelled || r.cancelled;
    if (options_.compute_variance) stats->variance_of_mean = std::move(r.variance_of_mean);
    stats->direct = std::move(r.aux);
  }
  return std::move(r.image);
}

Image ImagePass::compose(const RadianceState& state, ImagePassStats* stats) const {
  if (options_.gather) {
    ImagePassStats local;
    Image image = gather_image(state, &local);
    if (options_.progress) options_.progress(1.0);
    if (stats) *stats = local;
    return image;
  }
  const auto t0 = Clock::now();
  ImagePassStats local;
  Image image, diffuse;
  bool cached = false;
  {
    std::lock_guard<std::mutex> lock(direct_mutex_);
    cached = direct_cache_.has_value();
  }
  if (cached) {  // a later compose (--write-every): only the indirect part is new
    image = direct_image(&local);
    diffuse = diffuse_indirect_image(state, &local);
  } else {
    // One primary ray per camera sample for Le + direct (the image) and Ld_ind (the aux layer).
    const VertexRadiance vr = indirect_vertex_radiance(state);
    const World& world = *world_;
    const int direct_samples = options_.direct_samples;
    FilmResult r = render_film(camera_.width, camera_.height,
                               film_options(derived_seed(options_.seed, kDirectSalt), 0.0, 0.95),
                               [&](float px, float py, Rng& rng, Rgb& indirect) -> Rgb {
                                 Ray ray;
                                 Hit hit;
                                 if (!primary_ray(rays_, px, py, ray) || !world.caster().intersect(ray, hit))
                                   return Rgb{0.0f};
                                 indirect = vr.at(hit.prim, hit.front, hit.b1, hit.b2);
                                 const SurfacePoint x = make_surface_point(world, hit);
                                 return emitted_radiance(world, hit.prim, hit.front) +
                                        estimate_direct(world, emitters_, x, -ray.dir, rng, direct_samples);
                               });
    local.direct_seconds = seconds_since(t0);
    local.primary_rays += r.samples;
    local.passes = r.passes;
    local.camera_samples = r.samples;
    local.noise = r.noise;
    local.cancelled = r.cancelled;
    image = std::move(r.image);
    diffuse = std::move(r.aux);
    if (!r.cancelled && !r.timed_out) {
      std::lock_guard<std::mutex> lock(direct_mutex_);
      direct_cache_ = image;
    }
  }
  local.direct = image;
  const auto t1 = Clock::now();
  const Image glossy = glossy_image(state, &local);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    Rgb indirect = diffuse.pixels[i] + glossy.pixels[i];
    if (options_.clamp_negative) indirect = Rgb{std::max(0.0f, indirect.r), std::max(0.0f, indirect.g), std::max(0.0f, indirect.b)};
    image.pixels[i] += indirect;
  }
  if (options_.progress) options_.progress(1.0);
  local.indirect_seconds = seconds_since(t1);
  local.seconds = seconds_since(t0);
  if (stats) *stats = local;
  return image;
}

}  // namespace metrolux
