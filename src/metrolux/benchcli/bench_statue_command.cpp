// `metrolux bench statue [SCENE]`: the solver noise of Metropolis iteration against
// plain shooting where the paper says Metropolis pays off, on small high-albedo patches. Each
// configuration (an ablation: the paper's chain, then each mechanism of docs/DESIGN.md §6 added)
// is solved with several seeds on the same patches; each solution is shown as a `--preview`
// image (Le + Ld interpolated, render/patch_view.h) and compared with the preview of a long
// shooting run. Errors are relative rms over three pixel sets: the statue (pixels whose first
// hit has the statue's material), the rest (the room's large patches) and the whole image.
// Ratios to shooting are printed at equal rays and at equal time (error ∝ 1/√time: the ratio
// times √(time / shooting's time), with the solver's process CPU time, which a loaded machine
// inflates far less than the wall-clock seconds also printed). The reference's own noise
// (shooting's at the reference budget, known from the shooting rows) is subtracted from every
// squared error.
#include "metrolux/benchcli/bench_statue.h"
#include "metrolux/image/image.h"
#include "metrolux/cli/common.h"
#include "metrolux/cli/settings.h"
#include "metrolux/render/patch_view.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <cmath>
#include <exception>
#include <string>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace metrolux::cli {
namespace {

constexpr const char* kDefaultScene = "tests/data/statue_room/statue_room.json";

struct BenchStatueArgs {
  std::string scene = kDefaultScene;
  std::string material = "default";  // the bust of statue_room (a PLY: assimp's default material)
  int seeds = 3;
  long long reference_rays = 16'000'000;
  // The ablation of docs/RESULTS.md: the paper's chain, then each mechanism added, then the default.
  std::string configs =
      "shooting,paper,local,local+large0.8,local+large0.8+connect0.2,local+large0.8+gather0.2,"
      "local+large0.8+connect0.2+gather0.2,local+large0.8+connect0.2+gather0.2+complement,default+plainweights,default,"
      "default+floor0.1";
  std::string write_prefix;  // write the first seed's previews as <prefix><config>.png
  RunSettings settings = [] {
    RunSettings s;
    s.auto_patches = false;
    s.tessellation.target_patches = 23000;  // the 23,000 patches
    return s;
  }();
  SettingsBinding binding;
  bool json = false;
  bool quiet = false;
};

enum PixelSet { kStatue, kRest, kAll, kSets };
const char* const kSetNames[kSets] = {"statue", "rest", "all"};

struct Masks {
  std::vector<uint8_t> set[kSets];
  size_t count[kSets] = {0, 0, 0};
};

Masks pixel_masks(const World& world, const Camera& cam, const std::string& material) {
  Masks m;
  const size_t n = static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height);
  for (auto& s : m.set) s.assign(n, 0);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      Ray ray{cam.eye, cam.ray_direction(x + 0.5f, y + 0.5f)};
      Hit hit;
      if (!world.caster().intersect(ray, hit)) continue;
      const size_t i = static_cast<size_t>(y) * cam.width + x;
      const bool statue = world.material(hit.prim).name == material;
      m.set[statue ? kStatue : kRest][i] = 1;
      m.set[kAll][i] = 1;
    }
  for (int s = 0; s < kSets; ++s)
    for (uint8_t v : m.set[s]) m.count[s] += v;
  return m;
}

// Squared error and squared reference over a pixel set (luminance).
struct ErrorSums {
  double err2[kSets] = {0, 0, 0}, ref2[kSets] = {0, 0, 0};
  double pr[kSets] = {0, 0, 0}, p2[kSets] = {0, 0, 0};  // for the scale of image against reference
};

ErrorSums compare(const Image& img, const Image& ref, const Masks& m) {
  ErrorSums e;
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const double p = luminance(img.pixels[i]), r = luminance(ref.pixels[i]);
    for (int s = 0; s < kSets; ++s)
      if (m.set[s][i]) {
        e.err2[s] += (p - r) * (p - r);
        e.ref2[s] += r * r;
        e.pr[s] += p * r;
        e.p2[s] += p * p;
      }
  }
  return e;
}

struct Config {
  std::string name;
  SolverOptions options;
};

// The ablation's configurations, from the base options (the command line's).
Config make_config(const std::string& name, const SolverOptions& base) {
  Config c{name, base};
  SolverOptions& o = c.options;
  o.method = SolverMethod::metropolis;
  o.local_small_steps = false;
  o.large_step_probability = 0.5;  // the paper's (§2.5)
  o.connection_share = 0;
  o.gathering_share = 0;
  o.area_floor_quantile = 0;
  o.receiver_complement = false;
  o.stratified_independent_steps = false;
  if (name == "shooting" || name == "shooting+qmc") {
    o.method = SolverMethod::shooting;
    o.stratified_shooting = name == "shooting+qmc";  // a side figure: --method shooting stays plain
    return c;
  }
  if (name == "default" || name.rfind("default+", 0) == 0) {
    o = base;  // the command line's options (SolverOptions' defaults unless given)
    o.method = SolverMethod::metropolis;
  }
  // "paper" or '+'-joined mechanisms: local, connect, gather, floor, step, large, complement, plainweights, nomis,
  // qmc (stratified independent steps), noqmc
  if (name == "paper" || name == "default") return c;
  size_t start = name.rfind("default+", 0) == 0 ? 8 : 0;
  while (start <= name.size()) {
    size_t end = name.find('+', start);
    if (end == std::string::npos) end = name.size();
    const std::string part = name.substr(start, end - start);
    // A part may carry its value: connect0.7, floor0.05, step0.03, large0.7.
    auto value = [&](const char* key, double fallback) {
      const size_t n = std::char_traits<char>::length(key);
      if (part.size() == n) return fallback;
      try {
        return std::stod(part.substr(n));
      } catch (const std::exception&) {
        usage_fail("--configs: '{}' is not {} followed by a number", part, key);
      }
    };
    auto is = [&](const char* key) { return part.rfind(key, 0) == 0; };
    if (part == "local")
      o.local_small_steps = true;
    else if (part == "complement")
      o.receiver_complement = true;
    else if (part == "plainweights")
      o.receiver_complement = false;
    else if (part == "nomis")
      o.large_step_mis = false;
    else if (part == "qmc")
      o.stratified_independent_steps = true;
    else if (part == "noqmc")
      o.stratified_independent_steps = false;
    else if (is("connect"))
      o.connection_share = value("connect", SolverOptions{}.connection_share);
    else if (is("gather"))
      o.gathering_share = value("gather", SolverOptions{}.gathering_share);
    else if (is("floor"))
      o.area_floor_quantile = value("floor", 0.05);
    else if (is("step"))
      o.small_step_size = value("step", o.small_step_size);
    else if (is("large"))
      o.large_step_probability = value("large", o.large_step_probability);
    else
      usage_fail(
          "--configs: unknown configuration part '{}' in '{}' (expected shooting, shooting+qmc, "
          "paper, default or local/connect/gather/floor/step/large/complement/plainweights/nomis/qmc/noqmc "
          "joined by '+')",
          part, name);
    start = end + 1;
  }
  return c;
}

struct Row {
  std::string name;
  double err2[kSets] = {0, 0, 0}, ref2[kSets] = {0, 0, 0};
  double seconds = 0, cpu_seconds = 0, acceptance = 0, b_mean = 0, b2 = 0;
  double scale[kSets] = {0, 0, 0};  // sum over runs of Σ p r / Σ r² (1: no scale error)
  int runs = 0;
};

int run_bench_statue(BenchStatueArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (!std::filesystem::exists(a.scene))
    usage_fail("{}: no such scene (run from the repository, or name a scene with a statue and --material)", a.scene);
  Scene scene = load_scene(a.scene);
  RunSettings e = a.settings;
  apply_scene_settings(e, scene.settings, a.binding);
  const Camera cam = scene.camera;
  World world(std::move(scene), e.world_options());
  const Masks masks = pixel_masks(world, cam, a.material);
  if (masks.count[kStatue] == 0)
    fail("{}: no pixel sees material '{}' (name the statue's material with --material)", a.scene, a.material);
  FILE* out = a.json ? stderr : stdout;
  std::fprintf(out,
               "%s: %zu patches, %dx%d pixels (%zu on the statue '%s'), %lld rays, %d seeds, reference %lld "
               "shooting rays\n",
               a.scene.c_str(), world.patch_count(), cam.width, cam.height, masks.count[kStatue], a.material.c_str(),
               e.solver.rays, a.seeds, a.reference_rays);
  std::fflush(out);

  PatchViewOptions pv;
  pv.threads = e.threads;
  auto preview = [&](const RadianceState& st) { return render_patch_view(world, cam, st, vertex_radiance_of(st), pv); };
  SolverOptions base = e.solver_options();
  base.time_seconds = 0;
  SolverOptions ro = base;
  ro.method = SolverMethod::shooting;
  ro.rays = a.reference_rays;
  ro.seed = 1'000'003;
  SolverStats rstats;
  const Image ref = preview(solve(world, ro, &rstats));
  std::fprintf(out, "reference: %.1f s\n", rstats.seconds);

  std::vector<Row> rows;
  size_t start = 0;
  while (start <= a.configs.size()) {
    size_t end = a.configs.find(',', start);
    if (end == std::string::npos) end = a.configs.size();
    Config c = make_config(a.configs.substr(start, end - start), base);
    start = end + 1;
    c.options.validate();
    Row row;
    row.name = c.name;
    for (int k = 0; k < a.seeds; ++k) {
      SolverOptions o = c.options;
      o.seed = base.seed + static_cast<uint64_t>(k);
      SolverStats st;
      const double cpu0 = process_cpu_seconds();
      const RadianceState solved = solve(world, o, &st);
      row.cpu_seconds += process_cpu_seconds() - cpu0;
      const Image img = preview(solved);
      if (k == 0 && !a.write_prefix.empty()) write_image(img, a.write_prefix + c.name + ".png");
      const ErrorSums es = compare(img, ref, masks);
      for (int s = 0; s < kSets; ++s) {
        row.err2[s] += es.err2[s];
        row.ref2[s] += es.ref2[s];
        row.scale[s] += es.ref2[s] > 0 ? es.pr[s] / es.ref2[s] : 0.0;
      }
      row.seconds += st.seconds;
      row.acceptance += st.acceptance_rate;
      row.b_mean += st.b;
      row.b2 += st.b * st.b;
      ++row.runs;
    }
    rows.push_back(row);
  }
  // The reference noise: shooting's squared error at `rays` scaled by rays / reference_rays.
  const Row* shoot = nullptr;
  for (const Row& r : rows)
    if (r.name == "shooting") shoot = &r;
  double ref_noise2[kSets] = {0, 0, 0};
  const double f = static_cast<double>(e.solver.rays) / static_cast<double>(a.reference_rays);
  if (shoot)
    for (int s = 0; s < kSets; ++s) ref_noise2[s] = shoot->err2[s] / shoot->runs * f / (1 + f);
  auto rel = [&](const Row& r, int s) {
    const double e2 = std::max(0.0, r.err2[s] / r.runs - ref_noise2[s]);
    return std::sqrt(e2 / (r.ref2[s] / r.runs));
  };
  nlohmann::json jrows = nlohmann::json::array();
  std::fprintf(
      out,
      "\n| config | seconds | CPU s | acceptance | b (rel. sd over seeds) | scale statue/rest | statue rel. rms | rest "
      "| all | "
      "statue ratio (equal rays) | statue ratio (equal time) | rest ratio (equal time) | all ratio (equal time) |\n");
  std::fprintf(out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    const double t = r.seconds / r.runs, cpu = r.cpu_seconds / r.runs;
    const double bm = r.b_mean / r.runs, bsd = std::sqrt(std::max(0.0, r.b2 / r.runs - bm * bm)) *
                                               std::sqrt(r.runs / std::max(1.0, r.runs - 1.0));
    double ratio_rays[kSets] = {0, 0, 0}, ratio_time[kSets] = {0, 0, 0};
    if (shoot)
      for (int s = 0; s < kSets; ++s) {
        const double es = rel(*shoot, s);
        ratio_rays[s] = es > 0 ? rel(r, s) / es : 0;
        ratio_time[s] = ratio_rays[s] * std::sqrt(cpu / (shoot->cpu_seconds / shoot->runs));
      }
    std::fprintf(
        out,
        "| %s | %.2f | %.2f | %.3f | %.3g (%.2f%%) | %.4f/%.4f | %.4f | %.4f | %.4f | %.3f | %.3f | %.3f | %.3f |\n",
        r.name.c_str(), t, cpu, r.acceptance / r.runs, bm, bm > 0 ? 100 * bsd / bm : 0.0, r.scale[kStatue] / r.runs,
        r.scale[kRest] / r.runs, rel(r, kStatue), rel(r, kRest), rel(r, kAll), ratio_rays[kStatue], ratio_time[kStatue],
        ratio_time[kRest], ratio_time[kAll]);
    std::fflush(out);
    nlohmann::json j = {{"config", r.name},
                        {"seconds", t},
                        {"cpu_seconds", cpu},
                        {"acceptance", r.acceptance / r.runs},
                        {"b", bm},
                        {"b_rel_sd", bm > 0 ? bsd / bm : 0.0}};
    j["statue_scale"] = r.scale[kStatue] / r.runs;
    j["rest_scale"] = r.scale[kRest] / r.runs;
    for (int s = 0; s < kSets; ++s) {
      j[std::string(kSetNames[s]) + "_rel_rms"] = rel(r, s);
      j[std::string(kSetNames[s]) + "_ratio_equal_rays"] = ratio_rays[s];
      j[std::string(kSetNames[s]) + "_ratio_equal_time"] = ratio_time[s];
    }
    jrows.push_back(j);
  }
  if (a.json)
    std::printf("%s\n", nlohmann::json({{"bench", "statue"},
                                        {"scene", a.scene},
                                        {"patches", world.patch_count()},
                                        {"rays", e.solver.rays},
                                        {"seeds", a.seeds},
                                        {"rows", jrows}})
                            .dump(2)
                            .c_str());
  return 0;
}

}  // namespace

Command add_bench_statue_command(CLI::App& bench) {
  auto a = std::make_shared<BenchStatueArgs>();
  CLI::App* sub = bench.add_subcommand(
      "statue",
      "Metropolis/shooting solver-noise ratios on a statue of small patches (the ablation of docs/DESIGN.md §6.5; "
      "default scene " +
          std::string(kDefaultScene) + ")");
  sub->add_option("scene", a->scene, "Scene with a statue")->capture_default_str();
  sub->add_option("--material", a->material, "The statue's material name")->capture_default_str();
  sub->add_option("--seeds", a->seeds, "Seeds per configuration")
      ->check(bound_validator(Bound<int>{1, 1'000'000}))
      ->capture_default_str();
  sub->add_option("--reference-rays", a->reference_rays, "Rays of the shooting reference")
      ->check(bound_validator(SolverOptions::kRaysRange))
      ->capture_default_str();
  sub->add_option("--configs", a->configs,
                  "Comma-separated configurations: shooting; paper (large steps 0.5, box steps); default (the "
                  "solver's options) or paper/default with parts local, connectS, gatherS, floorQ, stepS, largeP, "
                  "complement, plainweights, nomis joined by '+'")
      ->capture_default_str();
  sub->add_option("--write", a->write_prefix, "Write each configuration's first preview as <prefix><config>.png");
  a->binding = bind_settings(*sub, a->settings, kBenchSolverKeys);
  add_bench_output_flags(*sub, a->json, a->quiet);
  return {sub, [a] { return run_bench_statue(*a); }};
}

}  // namespace metrolux::cli
