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
#include "metrolux/cli/bench_noise.h"
#include "metrolux/cli/settings.h"
#include "metrolux/image/compare.h"
#include "metrolux/render/framing.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

namespace metrolux::cli {
namespace {

struct BenchNoiseArgs {
  std::vector<std::string> scenes;
  long long rays = 1'000'000;  // render's default
  std::vector<int> spp = {4, 8, 16};
  int seeds = 6;
  int width = 0, height = 0;  // 0: as `render` (the scene's camera, else framed at render's size)
  int threads = 0;
  uint64_t seed = 1;
  bool solver_seeds = false;
  bool pixel_strata = true;
  bool json = false;
  bool quiet = false;
};

struct Solved {
  std::unique_ptr<World> world;
  std::optional<RadianceState> state;
};

// The scene's camera (or a framing one at render's default size), resized by width/height if > 0.
Solved solve_scene(const std::string& name, const RunSettings& e, int width, int height, Camera& camera) {
  Scene scene = load_scene(name);
  camera = scene.has_camera ? scene.camera : frame_scene_camera(scene.mesh, e.width, e.height).camera;
  if (width > 0) camera.width = width;
  if (height > 0) camera.height = height;
  SolverOptions so = e.solver_options();
  Solved s;
  s.world = build_auto_patch_world(std::move(scene), so, {}, nullptr, nullptr, e.world_options());
  s.state.emplace(solve(*s.world, so));
  return s;
}

int run_bench_noise(BenchNoiseArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = {"cornell"};
  if (a.rays <= 0 || a.seeds < 2 || a.threads < 0 || a.width < 0 || a.height < 0 || a.spp.empty())
    usage_fail("bench noise: --rays must be positive, --seeds at least 2, --threads/--width/--height >= 0");
  for (int s : a.spp)
    if (s < 2 || s > ImagePassOptions::kMaxSpp) usage_fail("bench noise: every --spp must be in [2, {}]", ImagePassOptions::kMaxSpp);
  nlohmann::json rows = nlohmann::json::array();
  FILE* out = a.json ? stderr : stdout;
  std::fprintf(out, "| scene | pixels | solver seeds | spp | noise predicted | noise measured | ratio | relMSE predicted "
                    "| relMSE measured | ratio | relMSE pairs (compare) | CPU s/render |\n");
  std::fprintf(out, "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : a.scenes) {
    RunSettings e;
    e.seed = a.seed;
    e.threads = a.threads;
    e.solver.rays = a.rays;
    Camera camera;
    Solved shared;
    if (!a.solver_seeds) shared = solve_scene(name, e, a.width, a.height, camera);
    for (int spp : a.spp) {
      std::vector<Image> images;
      double predicted2 = 0, cpu = 0;
      std::vector<Image> variances;
      for (int k = 0; k < a.seeds; ++k) {
        RunSettings ek = e;
        ek.seed = a.seed + static_cast<uint64_t>(k);
        Solved own;
        if (a.solver_seeds) own = solve_scene(name, ek, a.width, a.height, camera);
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
      for (int k = 0; k + 1 < a.seeds; ++k) rel_measured += compare_images(images[k], images[k + 1]).rel_mse / (a.seeds - 1);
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
      std::fprintf(out, "| %s | %d | %s | %d | %.4f | %.4f | %.2f | %.3g | %.3g | %.2f | %.3g | %.2f |\n",
                   name.c_str(), camera.width * camera.height, a.solver_seeds ? "per render" : "one", spp, predicted,
                   measured, predicted / measured, rel_predicted, rel_across, rel_predicted / rel_across, rel_measured,
                   cpu / a.seeds);
      std::fflush(out);
      rows.push_back({{"scene", name}, {"width", camera.width}, {"height", camera.height},
                      {"solver_seeds", a.solver_seeds}, {"spp", spp}, {"seeds", a.seeds},
                      {"noise_predicted", predicted}, {"noise_measured", measured},
                      {"relmse_predicted", rel_predicted}, {"relmse_measured", rel_across},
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
  sub->add_option("--rays", a.rays, "Solver transfer rays before the image pass")->capture_default_str();
  sub->add_option("--spp", a.spp, "Camera samples per pixel, comma-separated (passes of 4 where divisible)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--seeds", a.seeds, "Image seeds per spp (from --seed on)")->capture_default_str();
  sub->add_option("--width", a.width, "Image width (0: as render)")->capture_default_str();
  sub->add_option("--height", a.height, "Image height (0: as render)")->capture_default_str();
  sub->add_option("--threads", a.threads, "Threads (0: all cores)")->capture_default_str();
  sub->add_option("--seed", a.seed, "First seed (and the solver's without --solver-seeds)")->capture_default_str();
  sub->add_flag("--solver-seeds", a.solver_seeds,
                "Solve once per seed too (as `metrolux render --seed k`): the measured noise includes the solution's");
  sub->add_flag("!--no-pixel-strata", a.pixel_strata,
                "The gather's numbers independent per camera sample (ImagePassOptions::pixel_strata off)");
  add_bench_output_flags(*sub, a.json, a.quiet);
  return {sub, [args] { return run_bench_noise(*args); }};
}

}  // namespace metrolux::cli
