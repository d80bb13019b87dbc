#include "metrolux/bench/benchmark.h"

#include "metrolux/raycast/ray_counter.h"

#include "metrolux/render/path_tracer.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

namespace metrolux {
namespace {

// Bumped whenever the reference estimator (path tracer) changes what it converges to, so that
// stale cache entries are not reused.
constexpr std::string_view kReferenceFormat = "metrolux-reference-v1";

}  // namespace

Fnv1a& Fnv1a::bytes(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    state_ ^= p[i];
    state_ *= 0x100000001b3ull;  // FNV 64-bit prime
  }
  return *this;
}

Fnv1a& Fnv1a::text(std::string_view s) {
  value(static_cast<uint64_t>(s.size()));
  return bytes(s.data(), s.size());
}

std::string reference_cache_key(const Scene& scene, const Camera& camera, const ReferenceSpec& spec) {
  Fnv1a h;
  h.text(kReferenceFormat);
  const TriangleMesh& m = scene.mesh;
  h.value(static_cast<uint64_t>(m.positions.size()));
  for (Vec3 p : m.positions) h.value(p.x).value(p.y).value(p.z);
  h.value(static_cast<uint64_t>(m.normals.size()));
  for (Vec3 n : m.normals) h.value(n.x).value(n.y).value(n.z);
  h.value(static_cast<uint64_t>(m.triangles.size()));
  for (const auto& t : m.triangles) h.value(t[0]).value(t[1]).value(t[2]);
  h.value(static_cast<uint64_t>(m.material_ids.size()));
  for (uint32_t id : m.material_ids) h.value(id);
  h.value(static_cast<uint64_t>(scene.materials.size()));
  auto rgb = [&h](Rgb c) { h.value(c.r).value(c.g).value(c.b); };
  for (const Material& mat : scene.materials) {
    rgb(mat.kd);
    rgb(mat.ks);
    h.value(mat.exponent);
    rgb(mat.Le);
    h.value(static_cast<uint8_t>(mat.two_sided_emission));
  }
  for (Vec3 v : {camera.eye, camera.target, camera.up}) h.value(v.x).value(v.y).value(v.z);
  h.value(camera.fov_y_deg).value(camera.width).value(camera.height);
  h.value(spec.spp).value(spec.seed).value(spec.max_depth);
  return fmt::format("{:016x}", h.digest());
}

std::string reference_file_name(const std::string& scene_spec, const Camera& camera, const ReferenceSpec& spec,
                                const std::string& key) {
  std::string stem = std::filesystem::path(scene_spec).stem().string();
  for (char& c : stem)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
  if (stem.empty()) stem = "scene";
  return fmt::format("{}-{}x{}-{}spp-{}.exr", stem, camera.width, camera.height, spec.spp, key);
}

ReferenceImage load_or_render_reference(const World& world, const Camera& camera, const ReferenceSpec& spec,
                                        int threads, const std::string& path) {
  namespace fs = std::filesystem;
  ReferenceImage out;
  out.path = path;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    try {
      Image cached = read_image(path);
      if (cached.width == camera.width && cached.height == camera.height) {
        out.image = std::move(cached);
        out.from_cache = true;
        log::info("reference: loaded from cache {}", path);
        return out;
      }
      log::warn("reference cache {}: size {}x{} instead of {}x{}, rendering it again", path, cached.width,
                cached.height, camera.width, camera.height);
    } catch (const Error& e) {
      log::warn("reference cache {} is unreadable ({}), rendering it again", path, e.what());
    }
  }
  PathTracerOptions pt;
  pt.max_depth = spec.max_depth;
  pt.film.spp = spec.spp;
  pt.film.seed = spec.seed;
  pt.film.threads = threads;
  log::info("reference: path tracing {}x{} at {} spp (cached afterwards in {})", camera.width, camera.height, spec.spp,
            path);
  PathTracer tracer(world, pt);
  FilmResult film = tracer.render(camera);
  out.image = std::move(film.image);
  out.seconds = film.seconds;
  write_image(out.image, path);  // temporary file renamed into place (util/atomic_file.h)
  log::info("reference: rendered in {:.1f} s, wrote {}", out.seconds, path);
  return out;
}

double solver_seconds_for(double total, double image_estimate) {
  return std::max(total - image_estimate, kMinSolverFraction * total);
}

ImagePassPlan plan_image_pass(double total, double fraction, int base_spp, double fixed_seconds, double compose_seconds,
                              int max_spp) {
  ImagePassPlan plan;
  const double per_spp = base_spp > 0 ? compose_seconds / base_spp : 0;
  if (!(fraction > 0) || !(per_spp > 0)) {
    plan.spp = base_spp;
  } else {
    // + 1e-9: a quotient that is an integer on paper must not floor to one less.
    const double spp = std::floor((fraction * total - fixed_seconds) / per_spp + 1e-9);
    plan.spp = static_cast<int>(std::clamp(spp, 1.0, static_cast<double>(max_spp)));
  }
  plan.seconds_estimate = fixed_seconds + per_spp * plan.spp;
  return plan;
}

MethodRun run_solver_method(const World& world, const Camera& camera, SolverMethod method, const MethodBudget& budget,
                            const MethodSettings& settings, const RadianceState* start_state) {
  MethodRun run;
  run.method = to_string(method);
  run.budget = budget;
  run.image_spp = settings.image.spp;
  const auto start = std::chrono::steady_clock::now();

  // The final gather reads only the final state, so under a time budget its pass is made after
  // the solve and renders passes of kPassSpp until the budget is spent (like the path tracer),
  // whatever the solve took; the smooth pass accumulates during the solve at a planned spp.
  constexpr int kPassSpp = 4, kMaxSppByTime = 4096;
  const bool image_by_time = budget.image_by_time && budget.kind == MethodBudget::Kind::time && settings.image.gather;
  std::optional<ImagePass> pass;
  if (!image_by_time) pass.emplace(world, camera, settings.image);
  double construct_seconds = seconds_since(start);

  SolverOptions so = settings.solver;
  so.method = method;
  so.time_seconds = 0;
  if (budget.kind == MethodBudget::Kind::time) {
    run.solver_time_budget = solver_seconds_for(budget.value, budget.image_seconds_estimate);
    so.time_seconds = run.solver_time_budget;
  } else {
    so.rays = static_cast<long long>(std::llround(budget.value));
  }
  SolverCallbacks callbacks;
  if (pass) callbacks.on_iteration = pass->iteration_callback();
  SolverStats stats;
  auto t0 = std::chrono::steady_clock::now();
  RadianceState state = solve(world, so, &stats, callbacks, start_state);
  run.solver_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  if (image_by_time) {
    ImagePassOptions io = settings.image;
    io.spp = kPassSpp;
    io.passes = kMaxSppByTime / kPassSpp;
    io.target_noise = 0;
    io.time_budget_seconds = std::max(0.02 * budget.value, budget.value - seconds_since(start));
    pass.emplace(world, camera, io);
  }
  ImagePassStats ips;
  run.image = pass->compose(state, &ips);
  if (image_by_time)
    run.image_spp = static_cast<int>(ips.primary_rays / (static_cast<long long>(camera.width) * camera.height));
  run.image_seconds = construct_seconds + seconds_since(t0);
  run.image_fixed_seconds = construct_seconds;
  run.seconds = seconds_since(start);
  run.steps = stats.steps;
  run.rays = stats.rays;
  run.camera_samples = ips.primary_rays;
  run.mrays_per_s = run.solver_seconds > 0 ? static_cast<double>(stats.rays) / run.solver_seconds * 1e-6 : 0;
  return run;
}

MethodRun run_path_method(const World& world, const Camera& camera, const MethodBudget& budget,
                          const MethodSettings& settings) {
  if (budget.kind != MethodBudget::Kind::time) fail("bench: the path tracer only runs with a time budget");
  MethodRun run;
  run.method = "path";
  run.budget = budget;
  const auto start = std::chrono::steady_clock::now();
  PathTracerOptions pt;
  pt.film.spp = settings.path_spp_per_pass;
  pt.film.passes = 1;  // with a time budget: no pass limit
  pt.film.time_budget_seconds = budget.value;
  pt.film.seed = settings.image.seed;
  pt.film.threads = settings.image.threads;
  PathTracer tracer(world, pt);
  const uint64_t rays_before = total_rays_cast();
  FilmResult film = tracer.render(camera);
  run.rays = static_cast<long long>(total_rays_cast() - rays_before);  // camera, shadow and bounce rays
  run.mrays_per_s = film.seconds > 0 ? static_cast<double>(run.rays) / film.seconds * 1e-6 : 0.0;
  run.image = std::move(film.image);
  run.seconds = seconds_since(start);
  run.image_seconds = film.seconds;
  run.camera_samples = film.samples;
  run.path_passes = film.passes;
  return run;
}

double reference_noise(const std::vector<ScoredRun>& runs, const std::string& scene, int reference_spp) {
  const ScoredRun* longest = nullptr;
  for (const ScoredRun& r : runs)
    if (r.scene == scene && r.run.method == "path" && r.error.pixels > 0 && std::isfinite(r.error.rel_mse) &&
        (!longest || r.run.camera_samples > longest->run.camera_samples))
      longest = &r;
  if (!longest || reference_spp <= 0) return 0;
  const double spp = static_cast<double>(longest->run.camera_samples) / static_cast<double>(longest->error.pixels);
  return longest->error.rel_mse * spp / (spp + reference_spp);
}

std::vector<ErrorRatio> error_ratios(const std::vector<ScoredRun>& runs, int reference_spp) {
  using Key = std::tuple<std::string, MethodBudget::Kind, double>;
  std::vector<Key> order;
  std::map<Key, std::map<std::string, double>> rel_mse;  // key -> method -> relMSE
  for (const ScoredRun& r : runs) {
    Key key{r.scene, r.run.budget.kind, r.run.budget.value};
    auto [it, inserted] = rel_mse.try_emplace(key);
    if (inserted) order.push_back(key);
    it->second[r.run.method] = r.error.rel_mse;
  }
  auto ratio = [](const std::map<std::string, double>& m, const std::string& other) -> std::optional<double> {
    auto a = m.find("metropolis"), b = m.find(other);
    if (a == m.end() || b == m.end() || !(b->second > 0) || !std::isfinite(b->second) || !std::isfinite(a->second))
      return std::nullopt;
    return a->second / b->second;
  };
  std::vector<ErrorRatio> out;
  for (const Key& key : order) {
    const auto& m = rel_mse.at(key);
    if (!m.count("metropolis")) continue;
    ErrorRatio e;
    std::tie(e.scene, e.kind, e.budget) = key;
    e.metropolis_over_shooting = ratio(m, "shooting");
    e.metropolis_over_path = ratio(m, "path");
    if (reference_spp > 0 && m.count("path")) {
      e.reference_noise = reference_noise(runs, e.scene, reference_spp);
      const double net_path = m.at("path") - e.reference_noise, net_m = m.at("metropolis") - e.reference_noise;
      if (net_path > 0 && std::isfinite(net_m)) e.metropolis_over_path_net = std::max(net_m, 0.0) / net_path;
    }
    out.push_back(e);
  }
  return out;
}

const char* to_string(MethodBudget::Kind kind) { return kind == MethodBudget::Kind::time ? "time" : "rays"; }

}  // namespace metrolux
