// `metrolux bench noise [SCENE...]`: is the image pass's noise estimate honest? For each scene
// and each --spp, the final gather is rendered with --seeds image seeds; the noise the film
// predicts from each render alone (render/film.h film_noise, the figure behind --image-noise and
// the progress bar) is set beside the noise measured across the renders (film_noise_across, the
// same metric), and the seed-to-seed relMSE of `metrolux compare` between renders k and k+1
// beside its prediction from the renders' variance_of_mean (2 V_c / (ref_c^2 + 0.01) per pixel and
// channel, ref the mean over the seeds). By default the solution is solved once (--seed) and only
// the image seed changes: the film can only see its own camera-sample noise. --solver-seeds
// solves once per seed too, exactly as `metrolux render --seed k --spp N` does, so the measured
// figures then include the solution's own noise seen through the gather.
#include "metrolux/benchcli/bench_noise.h"
#include "metrolux/cli/render_run.h"
#include "metrolux/cli/settings.h"
#include "metrolux/image/compare.h"
#include "metrolux/render/framing.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

namespace metrolux::cli {
namespace {

// bench noise's settings: the table's (cli/settings.h: rays, width, height, threads, seed, with
// render's defaults) and the command's own.
struct BenchNoiseArgs {
  std::vector<std::string> scenes;
  RunSettings settings;
  SettingsBinding binding;
  std::vector<int> spp = {4, 8, 16};
  int seeds = 6;
  bool solver_seeds = false;
  bool pixel_strata = true;
  bool json = false;
  bool quiet = false;
};

// The camera of `scene` as `render` makes it (the scene's, or a framing one at the settings'
// size; the size of `e` where the command line or the scene's render block set it).
Camera noise_camera(const Scene& scene, const RunSettings& e, const SettingsBinding& binding) {
  RenderRequest request;
  request.binding = binding;
  return make_render_camera(scene, request, e);
}

// --spp: every count at least 2 (a film's noise needs two samples); --seeds: at least 2 (a noise
// across renders needs two).
constexpr Bound<int> kNoiseSppRange{2, ImagePassOptions::kMaxSpp};
constexpr Bound<int> kSeedsRange{2, 1'000'000};

struct Solved {
  std::unique_ptr<World> world;
  std::optional<RadianceState> state;
};

// The world and solution of `e` on `scene` (the patches of e.patches, as `render`).
Solved solve_scene(Scene scene, const RunSettings& e) {
  SolverOptions so = e.solver_options();
  Solved s;
  s.world = build_patch_world(std::move(scene), e, e.auto_patches, so, nullptr, false).world;
  s.state.emplace(solve(*s.world, so));
  return s;
}

int run_bench_noise(BenchNoiseArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = {"cornell"};
  nlohmann::json rows = nlohmann::json::array();
  FILE* out = a.json ? stderr : stdout;
  std::fprintf(out,
               "| scene | pixels | solver seeds | spp | noise predicted | noise measured | ratio | relMSE predicted "
               "| relMSE measured | ratio | relMSE pairs (compare) | CPU s/render |\n");
  std::fprintf(out, "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : a.scenes) {
    const Scene scene = load_scene(name);
    RunSettings e = a.settings;  // the scene's settings below the command line, as render does
    apply_scene_settings(e, scene.settings, a.binding);
    const Camera camera = noise_camera(scene, e, a.binding);
    Solved shared;
    if (!a.solver_seeds) shared = solve_scene(scene, e);
    for (int spp : a.spp) {
      std::vector<Image> images;
      double predicted2 = 0, cpu = 0;
      std::vector<Image> variances;
      for (int k = 0; k < a.seeds; ++k) {
        RunSettings ek = e;
        ek.seed = e.seed + static_cast<uint64_t>(k);
        Solved own;
        if (a.solver_seeds) own = solve_scene(scene, ek);
        const Solved& s = a.solver_seeds ? own : shared;
        ImagePassOptions po = ek.image_pass_options();
        // `render`'s passes of kImagePassSpp (the pixels' sequences as the default's), spp in all.
        po.spp = spp % kImagePassSpp == 0 ? kImagePassSpp : spp;
        po.passes = spp / po.spp;
        po.compute_variance = true;
        po.pixel_strata = a.pixel_strata;
        const double c0 = process_cpu_seconds();
        ImagePass pass(*s.world, camera, po);
        ImagePassStats st;
        images.push_back(pass.compose(*s.state, &st));
        cpu += process_cpu_seconds() - c0;
        predicted2 += st.noise * st.noise / a.seeds;
        variances.push_back(std::move(st.variance_of_mean));
      }
      std::vector<const Image*> ptrs;
      for (const Image& im : images) ptrs.push_back(&im);
      const double measured = film_noise_across(ptrs);
      // Seed to seed as `metrolux compare` scores it, pairs (k, k+1), and its prediction.
      Image mean(camera.width, camera.height);
      for (const Image& im : images)
        for (size_t i = 0; i < im.pixels.size(); ++i) mean.pixels[i] += im.pixels[i] * (1.0f / a.seeds);
      double rel_measured = 0, rel_predicted = 0;
      for (int k = 0; k + 1 < a.seeds; ++k)
        rel_measured += compare_images(images[k], images[k + 1]).rel_mse / (a.seeds - 1);
      // The same with the seeds' mean as the reference (2x the variance across the seeds): the
      // pairs' figure is inflated by the noise of their reference in the denominator.
      double rel_across = 0;
      for (size_t i = 0; i < mean.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
          const double b = mean.pixels[i][c];
          double q = 0;
          for (const Image& im : images) q += (im.pixels[i][c] - b) * (im.pixels[i][c] - b);
          rel_across += 2.0 * q / (a.seeds - 1) / (b * b + 1e-2);
        }
      rel_across /= 3.0 * double(mean.pixels.size());
      for (const Image& v : variances) {
        double acc = 0;
        for (size_t i = 0; i < v.pixels.size(); ++i)
          for (int c = 0; c < 3; ++c) {
            const double b = mean.pixels[i][c];
            acc += 2.0 * v.pixels[i][c] / (b * b + 1e-2);
          }
        rel_predicted += acc / (3.0 * double(v.pixels.size())) / a.seeds;
      }
      const double predicted = std::sqrt(predicted2);
      std::fprintf(out, "| %s | %d | %s | %d | %.4f | %.4f | %.2f | %.3g | %.3g | %.2f | %.3g | %.2f |\n", name.c_str(),
                   camera.width * camera.height, a.solver_seeds ? "per render" : "one", spp, predicted, measured,
                   predicted / measured, rel_predicted, rel_across, rel_predicted / rel_across, rel_measured,
                   cpu / a.seeds);
      std::fflush(out);
      rows.push_back({{"scene", name},
                      {"width", camera.width},
                      {"height", camera.height},
                      {"solver_seeds", a.solver_seeds},
                      {"spp", spp},
                      {"seeds", a.seeds},
                      {"noise_predicted", predicted},
                      {"noise_measured", measured},
                      {"relmse_predicted", rel_predicted},
                      {"relmse_measured", rel_across},
                      {"relmse_pairs", rel_measured},
                      {"cpu_seconds_per_render", cpu / a.seeds}});
    }
  }
  if (a.json) std::printf("%s\n", nlohmann::json{{"bench", "noise"}, {"rows", rows}}.dump(2).c_str());
  return 0;
}

}  // namespace

Command add_bench_noise_command(CLI::App& bench) {
  auto args = std::make_shared<BenchNoiseArgs>();
  BenchNoiseArgs& a = *args;
  CLI::App* sub = bench.add_subcommand(
      "noise",
      "The image pass's noise estimate (--image-noise, the progress bar) against the noise measured across image "
      "seeds, at each --spp (default scene: cornell)");
  sub->add_option("scenes", a.scenes, "Scenes (built-in names or files)");
  a.binding =
      bind_settings(*sub, a.settings,
                    {{"rays", "", "Solver transfer rays before the image pass"},
                     {"width", "", "Image width (default: the scene camera's; a framed scene's this, as render)"},
                     {"height", "", "Image height (default: the scene camera's; a framed scene's this, as render)"},
                     {"threads"},
                     {"seed", "", "First seed (and the solver's without --solver-seeds)"},
                     {"patches"}});
  sub->add_option("--spp", a.spp, "Camera samples per pixel, comma-separated (passes of 4 where divisible)")
      ->delimiter(',')
      ->check(bound_validator(kNoiseSppRange))
      ->capture_default_str();
  sub->add_option("--seeds", a.seeds, "Image seeds per spp (from --seed on)")
      ->check(bound_validator(kSeedsRange))
      ->capture_default_str();
  sub->add_flag("--solver-seeds", a.solver_seeds,
                "Solve once per seed too (as `metrolux render --seed k`): the measured noise includes the solution's");
  sub->add_flag("!--no-pixel-strata", a.pixel_strata,
                "The gather's numbers independent per camera sample (ImagePassOptions::pixel_strata off)");
  add_bench_output_flags(*sub, a.json, a.quiet);
  return {sub, [args] { return run_bench_noise(*args); }};
}

}  // namespace metrolux::cli
