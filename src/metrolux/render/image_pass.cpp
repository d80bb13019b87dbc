// The image pass (docs/DESIGN.md §8): the final gather (path tracer paths ended on the solution),
// or the smooth mode's direct light per camera sample, indirect main part interpolated over the
// mesh and glossy indirect term accumulated per G-buffer sample over the solver's iterations.
// See image_pass.h for the estimators.
#include "metrolux/render/image_pass.h"
#include "metrolux/util/timer.h"

#include "metrolux/render/direct.h"
#include "metrolux/render/primary_wave.h"
#include "metrolux/render/surface_point.h"
#include "metrolux/util/error.h"

#include <algorithm>
#include <chrono>
#include <cmath>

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
constexpr uint64_t kDirectSalt = 0, kDiffuseSalt = 1, kGlossySalt = 2, kGatherSalt = 3, kGuideSalt = 4;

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
  check_bound("image.gather_guide", guide.fraction, GatherGuideOptions::kFractionRange);
  check_bound("image.gather_guide_rays", guide.rays_per_cell, GatherGuideOptions::kRaysRange);
  check_bound("image.gather_guide_grid", guide.grid, GatherGuideOptions::kGridRange);
  check_bound("image.gather_distance", gather_short_factor, kGatherDistanceRange);
  check_bound("image.image_noise", target_noise, kNoiseRange);
  check_bound("image.image_time", time_budget_seconds, kTimeRange);
  check_bound("image.wave_samples", wave_samples, kWaveSamplesRange);
}

ImagePass::ImagePass(const World& world, const Camera& camera, const ImagePassOptions& options)
    : world_(&world),
      camera_(camera),
      rays_(camera.rays()),
      options_(options),
      emitters_(world),
      tracer_(world, gather_tracer_options(options)) {
  if (camera.width <= 0 || camera.height <= 0)
    fail("image pass: image size must be positive (got {}x{})", camera.width, camera.height);
  options.validate();
  smooth_ = build_smooth_vertices(world.mesh(), options.crease_angle_deg);
  if (!options.gather) build_snapshot_rows();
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

// ---- glossy snapshots ------------------------------------------------------------------------

void ImagePass::build_snapshot_rows() {
  const int m = options_.glossy_spp;
  if (m == 0) return;
  const World& world = *world_;
  // The view pyramid, widened by 2 pixels (a camera sample lies within 1 pixel of the image for
  // either filter): planes through the eye, inside where dot(n, p - eye) >= 0. A triangle with
  // all its vertices outside one plane is never hit by a primary ray.
  const float w = static_cast<float>(camera_.width), h = static_cast<float>(camera_.height);
  auto film = [&](float px, float py) { return rays_.corner + rays_.dx * px + rays_.dy * py; };
  const Vec3 corners[4] = {film(-2, -2), film(w + 2, -2), film(w + 2, h + 2), film(-2, h + 2)};
  const Vec3 centre = film(0.5f * w, 0.5f * h);
  Vec3 planes[4];
  for (int i = 0; i < 4; ++i) {
    planes[i] = cross(corners[i], corners[(i + 1) % 4]);
    if (dot(planes[i], centre) < 0) planes[i] = -planes[i];
  }
  const TriangleMesh& mesh = world.mesh();
  auto outside_view = [&](size_t p) {
    for (const Vec3& n : planes) {
      bool all_out = true;
      for (uint32_t v : mesh.triangles[p]) all_out = all_out && dot(n, mesh.positions[v] - camera_.eye) < 0;
      if (all_out) return true;
    }
    return false;
  };
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (!world.material(p).is_glossy() || outside_view(p)) continue;
    const PatchGeometry g = world.patch(p);
    const float eye_side = dot(camera_.eye - g.p0, g.normal);  // > 0: the eye is on the front's side
    for (bool front : {true, false}) {
      if (!(front ? eye_side > 0 : eye_side < 0)) continue;  // the camera cannot see that side
      if (row_of_side_.empty()) row_of_side_.assign(2 * world.patch_count(), UINT32_MAX);
      row_of_side_[side_index(p, front)] = static_cast<uint32_t>(row_sides_.size());
      row_sides_.push_back(static_cast<uint32_t>(side_index(p, front)));
    }
  }
  snapshots_.assign(row_sides_.size() * static_cast<size_t>(m), Representative{});
  slot_iteration_.assign(static_cast<size_t>(m), -1);
}

int ImagePass::glossy_slot_iteration(int j) const {
  std::lock_guard<std::mutex> lock(glossy_mutex_);
  return j >= 0 && static_cast<size_t>(j) < slot_iteration_.size() ? slot_iteration_[static_cast<size_t>(j)] : -1;
}

size_t ImagePass::wave_block(int rays_per_sample) const {
  const int by_rays = ImagePassOptions::kWaveRays / std::max(1, rays_per_sample);
  return static_cast<size_t>(std::max(1, std::min(options_.wave_samples, by_rays)));
}

Vec3 ImagePass::glossy_direction(size_t side, Vec3 w_eye) const {
  if (!options_.glossy_per_patch) return w_eye;
  const PatchGeometry& p = world_->patch(RadianceState::patch_of(side));
  const Vec3 to_eye = camera_.eye - p.point(1.0f / 3.0f, 1.0f / 3.0f);
  const float len = length(to_eye);
  return len > 0 ? to_eye / len : w_eye;
}

void ImagePass::on_iteration(const RadianceState& state, const IterationStats& stats) {
  if (stats.burn_in || stats.steps <= 0 || row_sides_.empty()) return;
  std::lock_guard<std::mutex> lock(glossy_mutex_);
  glossy_steps_ += stats.steps;
  // Weighted reservoirs of one item: slot j takes this iteration with probability
  // steps / (steps so far), so it holds iteration k with probability steps_k / total in the end.
  // Slot j's number is u + j/M (mod 1) for one uniform u per iteration: uniform for every slot
  // and independent across iterations (so each slot is such a reservoir), while the slots that
  // take an iteration are M p of them give or take one (not binomially many).
  const double p_take = static_cast<double>(stats.steps) / static_cast<double>(glossy_steps_);
  Rng rng(derived_seed(options_.seed, kGlossySalt), static_cast<uint64_t>(glossy_iterations_));
  const double u = rng.uniform_double();
  const size_t m = slot_iteration_.size();
  std::vector<size_t> taken;
  for (size_t j = 0; j < m; ++j) {
    double u_j = u + static_cast<double>(j) / static_cast<double>(m);
    if (u_j >= 1.0) u_j -= 1.0;
    if (!(u_j < p_take)) continue;
    slot_iteration_[j] = glossy_iterations_;
    taken.push_back(j);
  }
  if (!taken.empty()) {
    for (size_t row = 0; row < row_sides_.size(); ++row) {
      const Representative& rep = state.glossy(row_sides_[row]).rep_ind;
      for (size_t j : taken) snapshots_[row * m + j] = rep;
    }
  }
  ++glossy_iterations_;
}

Rgb ImagePass::glossy_term(const RadianceState& state, size_t side, Vec3 w_eye, const PixelSequence& seq) const {
  if (row_of_side_.empty()) return Rgb{0.0f};
  const uint32_t row = row_of_side_[side];
  if (row == UINT32_MAX) return Rgb{0.0f};
  const Vec3 w = glossy_direction(side, w_eye);
  if (glossy_steps_ == 0) return state.difference_term(side, w, /*indirect=*/true);  // no snapshot yet
  const size_t m = slot_iteration_.size();
  // Stratified over the pixel's camera samples: consecutive samples take consecutive slots from
  // a random start (the pixel's key), so each slot is equally likely for every sample.
  const size_t j = static_cast<size_t>((seq.index + seq.key) % m);
  const Rgb v = state.shape(snapshots_[row * m + j], side, w) * state.C(side, true);
  return is_finite(v) ? v : Rgb{0.0f};
}

Rgb ImagePass::indirect_term(const RadianceState& state, const VertexRadiance& vr, const Ray& ray, const Hit& hit,
                             const PixelSequence& seq) const {
  // The patch's diffuse light at the point, scaled by the point's albedo over the patch's
  // (textures: world/surface_texture.h albedo_ratio).
  Rgb diffuse = vr.at(hit.prim, hit.front, hit.b1, hit.b2);
  if (world_->textures().textured()) diffuse *= world_->textures().albedo_ratio(hit.prim, hit.b1, hit.b2, hit.t);
  return diffuse + glossy_term(state, side_index(hit.prim, hit.front), -ray.dir, seq);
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
  FilmResult r = render_film(
      camera_.width, camera_.height, film_options(derived_seed(options_.seed, kDirectSalt), 0.0, 0.8),
      [&](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> aux) {
        direct_block(samples, rng, L, aux, nullptr, nullptr);
      },
      wave_block(2 * options_.direct_samples));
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

void ImagePass::direct_block(std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> aux,
                             const RadianceState* state, const VertexRadiance* vr) const {
  const World& world = *world_;
  thread_local PrimaryWave primary;  // buffers reused block after block
  thread_local DirectWave direct;
  primary.cast(world, rays_, samples);
  direct.reset(world, emitters_);
  for (size_t i = 0; i < samples.size(); ++i) {
    const Hit& hit = primary.hits[i];
    if (!hit.valid()) continue;
    if (state) aux[i] = indirect_term(*state, *vr, primary.rays[i], hit, samples[i].seq);
    direct.add(make_surface_point(world, hit), -primary.rays[i].dir, rng, options_.direct_samples);
  }
  direct.cast();
  size_t point = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Hit& hit = primary.hits[i];
    if (hit.valid()) L[i] = emitted_radiance(world, hit, primary.rays[i].dir) + direct.value(point++);
  }
}

FilmResult ImagePass::part_film(uint64_t salt, double from, double to, const HitRadianceFn& radiance) const {
  FilmOptions fo = film_options(derived_seed(options_.seed, salt), from, to);
  fo.time_budget_seconds = 0;  // a smooth, cheap term: one pass is plenty
  fo.deadline = {};
  fo.on_pass = nullptr;
  fo.target_noise = 0;
  fo.passes = 1;
  const World& world = *world_;
  return render_film(
      camera_.width, camera_.height, fo,
      [&](std::span<const CameraSample> samples, Rng&, std::span<Rgb> L, std::span<Rgb>) {
        thread_local PrimaryWave primary;
        primary.cast(world, rays_, samples);
        for (size_t i = 0; i < samples.size(); ++i)
          if (primary.hits[i].valid()) L[i] = radiance(primary.rays[i], primary.hits[i], samples[i].seq);
      },
      wave_block(1));
}

Image ImagePass::diffuse_indirect_image(const RadianceState& state, ImagePassStats* stats) const {
  const VertexRadiance vr = indirect_vertex_radiance(state);
  FilmResult r = part_film(kDiffuseSalt, 0.8, 0.95, [&](const Ray&, const Hit& hit, const PixelSequence&) {
    Rgb diffuse = vr.at(hit.prim, hit.front, hit.b1, hit.b2);
    if (world_->textures().textured()) diffuse *= world_->textures().albedo_ratio(hit.prim, hit.b1, hit.b2, hit.t);
    return diffuse;
  });
  if (stats) {
    stats->primary_rays += r.samples;
    stats->cancelled = stats->cancelled || r.cancelled;
  }
  return std::move(r.image);
}

void ImagePass::glossy_stats(ImagePassStats& stats) const {
  stats.glossy_samples = snapshots_.size();
  stats.glossy_steps = glossy_steps_;
  stats.glossy_iterations = glossy_iterations_;
  stats.glossy_fallback = glossy_steps_ == 0 && !snapshots_.empty();
}

Image ImagePass::glossy_image(const RadianceState& state, ImagePassStats* stats) const {
  std::lock_guard<std::mutex> lock(glossy_mutex_);
  if (snapshots_.empty()) {
    if (stats) glossy_stats(*stats);
    return Image(camera_.width, camera_.height, Rgb{0.0f});
  }
  FilmResult r = part_film(kGlossySalt, 0.0, 1.0, [&](const Ray& ray, const Hit& hit, const PixelSequence& seq) {
    return glossy_term(state, side_index(hit.prim, hit.front), -ray.dir, seq);
  });
  if (stats) {
    glossy_stats(*stats);
    stats->primary_rays += r.samples;
    stats->cancelled = stats->cancelled || r.cancelled;
  }
  return std::move(r.image);
}

Image ImagePass::gather_image(const RadianceState& state, ImagePassStats* stats) const {
  const auto t0 = Clock::now();
  const World& world = *world_;
  const SolutionGather gather(world, state, smooth_, options_.gather_short_factor);
  GatherGuide guide;
  if (options_.guide.fraction > 0) {
    GatherGuideOptions go = options_.guide;
    go.threads = options_.threads;
    guide = GatherGuide(world, gather, guide_points(world, rays_, camera_.width, camera_.height), go,
                        derived_seed(options_.seed, kGuideSalt));
  }
  const int n = options_.gather_rays;
  FilmOptions fo = film_options(derived_seed(options_.seed, kGatherSalt), 0.0, 1.0);
  fo.compute_variance = options_.compute_variance;
  // One primary ray per camera sample serves the image and its direct part (the aux layer:
  // Le + the light the gather paths' first vertex receives straight from emitters).
  // In waves (docs/DESIGN.md §8.6): a block's primary rays in one coherent stream, then its
  // gather (GatherWave). Without pixel strata the gather's numbers come from rng, so a block is
  // one camera sample (rng is then drawn in the same order as sample by sample).
  const size_t block = options_.pixel_strata ? wave_block(n) : 1;
  FilmResult r = render_film(
      camera_.width, camera_.height, fo,
      [&](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> direct) {
        const size_t m = samples.size();
        thread_local PrimaryWave primary;  // buffers reused block after block
        thread_local GatherWave wave;
        primary.cast(world, rays_, samples);
        wave.reset(tracer_, &gather, n, options_.breadth_first, &guide);
        for (size_t i = 0; i < m; ++i) {
          const Hit& hit = primary.hits[i];
          if (!hit.valid()) continue;
          const SurfacePoint x = make_surface_point(world, hit);
          wave.add(x, -primary.rays[i].dir, rng, options_.pixel_strata ? &samples[i].seq : nullptr);
        }
        wave.cast(rng);
        size_t point = 0;
        for (size_t i = 0; i < m; ++i) {
          if (!primary.hits[i].valid()) continue;
          const Hit& hit = primary.hits[i];
          const Rgb Le = emitted_radiance(world, hit, primary.rays[i].dir);
          Rgb d{0.0f};
          const Rgb reflected = wave.reflected(point++, &d);
          direct[i] = Le + d;
          L[i] = Le + reflected;
        }
      },
      block);
  if (stats) {
    stats->seconds = seconds_since(t0);
    stats->indirect_seconds = stats->seconds;
    stats->primary_rays += r.samples;
    stats->passes = r.passes;
    stats->camera_samples = r.samples;
    stats->noise = r.noise;
    stats->cancelled = stats->cancelled || r.cancelled;
    if (options_.compute_variance) {
      stats->variance_of_mean = std::move(r.variance_of_mean);
      stats->stream_difference = std::move(r.stream_difference);
    }
    stats->direct = std::move(r.aux);
    stats->guide = guide.stats();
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
  Image image, indirect;  // Le + direct; Ld_ind + the glossy term
  bool cached = false;
  {
    std::lock_guard<std::mutex> lock(direct_mutex_);
    cached = direct_cache_.has_value();
  }
  const VertexRadiance vr = indirect_vertex_radiance(state);
  std::lock_guard<std::mutex> glossy_lock(glossy_mutex_);  // the films read the snapshots
  glossy_stats(local);
  if (cached) {  // a later compose (--write-every): only the indirect part is new
    image = direct_image(&local);
    FilmResult r = part_film(kDiffuseSalt, 0.8, 0.95, [&](const Ray& ray, const Hit& hit, const PixelSequence& seq) {
      return indirect_term(state, vr, ray, hit, seq);
    });
    local.primary_rays += r.samples;
    local.cancelled = local.cancelled || r.cancelled;
    indirect = std::move(r.image);
  } else {
    // One primary ray per camera sample for Le + direct (the image) and Ld_ind + the glossy term
    // (the aux layer).
    FilmResult r = render_film(
        camera_.width, camera_.height, film_options(derived_seed(options_.seed, kDirectSalt), 0.0, 0.95),
        [&](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> ind) {
          direct_block(samples, rng, L, ind, &state, &vr);
        },
        wave_block(2 * options_.direct_samples));
    local.direct_seconds = seconds_since(t0);
    local.primary_rays += r.samples;
    local.passes = r.passes;
    local.camera_samples = r.samples;
    local.noise = r.noise;
    local.cancelled = r.cancelled;
    image = std::move(r.image);
    indirect = std::move(r.aux);
    if (!r.cancelled && !r.timed_out) {
      std::lock_guard<std::mutex> lock(direct_mutex_);
      direct_cache_ = image;
    }
  }
  local.direct = image;
  const auto t1 = Clock::now();
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    Rgb v = indirect.pixels[i];
    if (options_.clamp_negative) v = Rgb{std::max(0.0f, v.r), std::max(0.0f, v.g), std::max(0.0f, v.b)};
    image.pixels[i] += v;
  }
  if (options_.progress) options_.progress(1.0);
  local.indirect_seconds = seconds_since(t1);
  local.seconds = seconds_since(t0);
  if (stats) *stats = local;
  return image;
}

}  // namespace metrolux
